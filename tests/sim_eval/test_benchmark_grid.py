"""The curation benchmark end to end at miniature size: data generation without rendering, stored banks that
replay exactly, a two-method x one-seed grid through ``python -m sim_eval.benchmark`` (Hydra multirun), the
report, resuming a finished grid, and the named errors for bad input."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sim_eval.maniskill import banks

REPO = Path(__file__).resolve().parents[2]
SIZES = ["dataset.build.n_rollouts=6", "dataset.build.n_demos=3", "dev=2", "test=3"]
TINY_JOB = ["train.steps=6", "train.save_every=3", "eval.max_steps=12", "train.batch_size=16"]

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def _run(args: list[str], cwd: Path = REPO) -> subprocess.CompletedProcess:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "HYDRA_FULL_ERROR": "0"}
    return subprocess.run(
        [sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=900
    )


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    root = tmp_path_factory.mktemp("benchmark")
    args = ["-m", "sim_eval.benchmark", f"out={root / 'out'}", "methods=vanilla,privileged", "seeds=0"]
    args += [*SIZES, f"paths.data_dir={root / 'data'}", *TINY_JOB]
    proc = _run(args)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return root, args, proc


def test_data_is_generated_unrendered_with_banks_and_fault_labels(grid):
    root, _, _ = grid
    data = root / "data" / "benchmark"
    manifest = json.loads((data / "manifest.json").read_text())
    assert manifest["params"]["rendered"] is False and manifest["params"]["rollouts"] == 6
    info = json.loads((data / "rollouts" / "meta" / "info.json").read_text())
    assert "observation.images.main" not in info["features"]  # no pixels were simulated or stored
    import pandas as pd

    table = pd.read_parquet(data / "rollouts" / "benchmark_episodes.parquet")
    assert len(table) == 6 and set(table["outcome"]) <= {"success", "failure"}
    for row in table.itertuples():
        for a, b in json.loads(row.fault_intervals):
            assert 0 <= a <= b < row.length
        assert (row.scenario == "clean") == (row.bad_chunks == 0)
    dev = banks.load_bank(data / "banks" / "dev.json")
    test = banks.load_bank(data / "banks" / "test.json")
    assert len(dev) == 2 and len(test) == 3 and not set(dev.seeds) & set(test.seeds)
    assert manifest["banks"]["test"]["hash"] == test.hash


def test_a_bank_state_gives_the_same_first_observation(grid, sim_env):
    from sim_eval.maniskill.recording import read_frame_values

    root, _, _ = grid
    bank = banks.load_bank(root / "data" / "benchmark" / "banks" / "test.json")
    first = []
    for seed in (bank.seeds[0], bank.seeds[1], bank.seeds[0]):
        sim_env.reset(seed=seed, options={"reconfigure": True})
        first.append(read_frame_values(sim_env))
    for key in first[0]:
        assert np.array_equal(first[0][key], first[2][key]), key
    assert not np.array_equal(first[0]["privileged.object_pos"], first[1]["privileged.object_pos"])


def test_grid_writes_results_per_state_and_the_report(grid):
    root, _, proc = grid
    out = root / "out"
    for method in ("vanilla", "privileged"):
        for step in (3, 6):
            r = json.loads((out / "results" / method / "seed_0" / f"step_{step}.json").read_text())
            assert r["method"] == method and r["step"] == step and 0 <= r["mean_success"] <= 1
            assert [e["state"] for e in r["episodes"]] == [0, 1, 2]
            assert (
                r["settings"]["bank"]
                == banks.load_bank(root / "data" / "benchmark" / "banks" / "test.json").hash
            )
    summary = json.loads((out / "summary.json").read_text())
    priv = summary["methods"]["privileged"]
    assert set(priv["vs"]) == {"vanilla"} and 0 <= priv["vs"]["vanilla"]["mcnemar"]["p_value"] <= 1
    assert priv["retained"] < summary["methods"]["vanilla"]["retained"] == 1.0
    assert 0 <= priv["bad_chunks"]["bad_share_of_kept"] <= 1
    assert (out / "table.md").read_text().count("| privileged |") == 1
    assert (out / "success_vs_step.png").stat().st_size > 0
    assert "2 of 2 jobs to run" in proc.stdout


def test_the_grid_records_each_jobs_times_and_the_idle_share(grid):
    root, _, proc = grid
    out = root / "out"
    timing = json.loads((out / "timing.json").read_text())
    jobs = {j["job"]: j for j in timing["jobs"]}
    assert set(jobs) == {"vanilla/seed_0", "privileged/seed_0"}
    for j in jobs.values():
        assert 0 < j["seconds"] == pytest.approx(j["end"] - j["start"], abs=0.01) and j["exit_code"] == 0
        assert (out / "runs" / j["job"] / "job_timing.json").is_file()
    g = timing["grid"]
    assert g["cores"] == 2 and g["jobs"] == 2 and 0 <= g["idle_share"] <= 1
    assert g["busy_core_s"] == pytest.approx(sum(j["seconds"] for j in jobs.values()), abs=0.05)
    assert timing["data"]["episodes"] == 9 and timing["jobs_run"] == 2
    assert "idle" in proc.stdout and str(out / "timing.json") in proc.stdout


def test_a_finished_grid_only_reaggregates(grid):
    _, args, _ = grid
    root = grid[0]
    before = (root / "out" / "timing.json").read_text()
    proc = _run(args)
    assert proc.returncode == 0 and "0 of 2 jobs to run" in proc.stdout, proc.stderr[-2000:]
    assert "re-aggregated in" in proc.stdout
    assert (root / "out" / "timing.json").read_text() == before  # the timing of the run that ran jobs stays
    assert json.loads((root / "out" / "rerun_timing.json").read_text())["jobs_run"] == 0


def test_a_visual_scorer_renders_what_it_scores_in_the_data_step(grid, tmp_path):
    """ARS (the sim_oracle test double) on the unrendered data: the data step renders the episodes it will
    score, once (the rollouts, the first dataset.max_episodes of them; not the demos), and the run reads
    them from the rendered copy; a rerun renders nothing."""
    root, _, _ = grid
    data = root / "data" / "benchmark"
    args = [
        "train.py",
        "experiment=maniskill_curation",
        "curation=ars",
        "vlm=sim_oracle",
        "stages=[curate]",
        "dataset.max_episodes=2",
        "dataset.build.image_size=32",
        "progress_bars=false",
        f"paths.data_dir={root / 'data'}",
        f"paths.cache_dir={tmp_path / 'cache'}",
    ]
    proc = _run([*args, f"hydra.run.dir={tmp_path / 'run'}"])
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "rendering the camera for 2 rollout episodes at 32 px" in proc.stdout + proc.stderr
    rendered = data / "rendered" / "32px"
    manifest = json.loads((rendered / "rollouts.json").read_text())
    source = json.loads((data / "manifest.json").read_text())
    assert manifest["key"]["source_fingerprint"] == source["fingerprint"]
    assert (manifest["key"]["episodes"], manifest["episodes_rendered"]) == (2, 2)
    assert not (rendered / "experts").exists()  # demos are not scored: not rendered
    info = json.loads((rendered / "rollouts" / "meta" / "info.json").read_text())
    assert info["total_episodes"] == 2
    assert info["features"]["observation.images.main"]["dtype"] == "video"
    assert info["features"]["observation.images.main"]["shape"] == [32, 32, 3]
    import pandas as pd

    scored = pd.read_parquet(tmp_path / "run" / "curate" / "progress.parquet")
    assert sorted(set(scored["dataset_episode_index"])) == [0, 1] and set(scored["dataset"]) == {
        "benchmark_rollouts"
    }
    report = json.loads((tmp_path / "run" / "report.json").read_text())
    roots = {d["name"]: d["root"] for d in report["config"]["dataset"]["datasets"]}
    assert roots["benchmark_rollouts"] == str(rendered / "rollouts")
    assert roots["benchmark_experts"] == str(data / "experts")
    again = _run([*args, f"hydra.run.dir={tmp_path / 'run2'}"])
    assert again.returncode == 0, again.stderr[-3000:]
    assert "rendering the camera" not in again.stdout + again.stderr


def test_bad_input_is_named(grid, tmp_path):
    root, _, _ = grid
    proc = _run(["-m", "sim_eval.benchmark", "methods=vanilla,dagger", f"out={tmp_path}"])
    assert proc.returncode == 2 and "known methods" in proc.stderr
    proc = _run(["-m", "sim_eval.benchmark", "seeds=a", f"out={tmp_path}"])
    assert proc.returncode == 2 and "seeds" in proc.stderr
    missing = _run(
        [
            "train.py",
            "experiment=maniskill_curation",
            f"paths.data_dir={tmp_path / 'none'}",
            f"hydra.run.dir={tmp_path / 'run'}",
        ]
    )
    assert missing.returncode == 2 and "benchmark_data" in missing.stderr


def test_rendering_is_a_separate_replay_pass(tmp_path):
    from sim_eval.datagen.benchmark_data import BenchmarkArgs, build

    out = tmp_path / "data"
    args = dict(out=out, rollouts=2, experts=1, dev=1, test=1, progress=False)
    plain = build(BenchmarkArgs(**args))
    rendered = build(BenchmarkArgs(**args, render=True, image_size=32))
    assert plain["fingerprint"] != rendered["fingerprint"] and rendered["params"]["rendered"] is True
    assert rendered["seconds"]["episodes_simulated"] == 0  # the states come from the cache, replayed
    assert rendered["seconds"]["episodes_rendered"] == 3
    from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec

    spec = DatasetSpec("r", "ars_learn/benchmark_rollouts", out / "rollouts", "rollout")
    catalog = EpisodeCatalog([spec], "observation.images.main", OutcomeSpec("feature", "next.success"))
    catalog.require_frames()
    frames = catalog.open(catalog.keys()[0]).frames(0, 2)
    assert frames.shape == (3, 32, 32, 3) and frames.dtype == np.uint8
