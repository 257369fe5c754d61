# ARS-Learn. `make demo` and `make test` set everything up first (idempotent: see scripts/setup.sh).
PY := .venv/bin/python
export PYTHONUNBUFFERED := 1

.PHONY: setup demo test lint bench clean-demo

setup:
	@bash scripts/setup.sh

demo: setup
	$(PY) train.py

test: setup
	$(PY) -m pytest

lint: setup
	.venv/bin/ruff check .
	.venv/bin/ruff format --check .

bench: setup
	@for f in bench/bench_*.py; do echo "== $$f"; $(PY) $$f || exit 1; done

clean-demo:
	rm -rf data/maniskill_demo
