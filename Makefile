# ARS-Learn. `make demo` and `make test` set everything up first (idempotent: see scripts/setup.sh).
PY := .venv/bin/python
export PYTHONUNBUFFERED := 1

.PHONY: setup demo benchmark test test-fast stress-tests lint bench acceptance clean-demo

setup:
	@bash scripts/setup.sh

# The embedded default: its data (200 mixed-quality rollouts + 100 expert episodes, no rendering) is made
# first, then curate -> train -> evaluate, with a vanilla policy trained and evaluated beside the curated one.
demo: setup
	$(PY) -m sim_eval.datagen.benchmark_data out=data/maniskill_mix rollouts=200 experts=100
	$(PY) train.py

# The curation benchmark (CPU-sized tab:libero): data, 8 methods x 3 seeds (two jobs at once), report.
benchmark: setup
	OMP_NUM_THREADS=1 $(PY) -m sim_eval.benchmark

# Two test processes (pytest-xdist), one test file each at a time: module fixtures are built once, and the
# many tests that wait on subprocesses, servers or simulators overlap (1,187 tests: 16.3 min in a fresh clone
# on 2 cores with an evaluation process running beside it, 2026-12-24).
test: setup
	$(PY) -m pytest -n 2 --dist loadfile

# The daily tier: no simulators, Ray, browser, PostgreSQL or GPU, nothing marked slow (docs/testing.md).
FAST := not (sim or libero or ray or browser or postgres or gpu or slow)
test-fast: setup
	$(PY) -m pytest -n 2 --dist loadfile -m "$(FAST)"

# The whole suite under CPU load, then every test that interrupts, kills or watches a process, looped.
stress-tests: setup
	bash scripts/stress_tests.sh

# One short run of every real part (GPU, VLM endpoint, pi0.5, simulators): make acceptance ARGS="vlm=... ..."
acceptance: setup
	$(PY) -m sim_eval.acceptance $(ARGS)

lint: setup
	.venv/bin/ruff check .
	.venv/bin/ruff format --check .

bench: setup
	@for f in bench/bench_*.py; do echo "== $$f"; $(PY) $$f || exit 1; done

clean-demo:
	rm -rf data/maniskill_demo data/maniskill_mix
