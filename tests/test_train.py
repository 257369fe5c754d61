"""End to end: ``python train.py stages=[curate]`` on tiny fixture datasets, and a cached rerun."""

import json
import subprocess
import sys

import pandas as pd
import pytest
from factories import datasets_override

from ars.common.config import REPO_ROOT

pytestmark = pytest.mark.slow  # each test runs train.py in a subprocess


def _run(tiny_data, tmp_path, run, *extra):
    datasets = datasets_override(tiny_data["demos"], tiny_data["rollouts"])
    return subprocess.run(
        [
            sys.executable,
            str(REPO_ROOT / "train.py"),
            "stages=[curate]",
            "dataset=lerobot",
            datasets,
            f"paths.data_dir={tmp_path / 'data'}",
            f"hydra.run.dir={tmp_path / run}",
            "curation.horizon=5",
            "progress_bars=false",
            *extra,
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )


@pytest.fixture(scope="module")
def first_run(tiny_data, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("train")
    proc = _run(tiny_data, tmp, "run1", "curation=privileged")
    assert proc.returncode == 0, proc.stderr[-3000:]
    return tmp, proc


def test_curate_writes_the_contract_files(first_run):
    tmp, proc = first_run
    run = tmp / "run1"
    sel = pd.read_parquet(run / "curate" / "selection.parquet")
    assert list(sel.columns)[:6] == ["episode_index", "frame_index", "progress", "delta", "kept", "source"]
    assert set(sel.source) == {"demo", "rollout"}
    assert sel[sel.source == "demo"].kept.all() and sel[sel.source == "demo"].progress.isna().all()
    roll = sel[sel.source == "rollout"]
    assert set(roll.episode_index) == {2, 3}  # the 4-frame rollout (episode 4) is shorter than H = 5
    assert roll.progress.between(0, 1).all()
    assert (roll.kept == (roll.delta > 0)).all()
    summary = json.loads((run / "curate" / "summary.json").read_text())
    assert summary["rule"] == "zero"
    assert summary["retained_ratio"] == pytest.approx(roll.kept.mean())
    assert summary["episodes"] == {"demo": 2, "rollout": 3, "rollout_success": 1, "rollout_failure": 2}
    report = json.loads((run / "report.json").read_text())
    assert report["stages"]["curate"]["retained_ratio"] == summary["retained_ratio"]
    md = (run / "report.md").read_text()
    assert "Retained ratio" in md and "progress_curves.png" in md
    assert (run / "curate" / "progress_curves.png").stat().st_size > 1000
    assert f"report: {run / 'report.md'}" in proc.stdout
    prog = pd.read_parquet(run / "curate" / "progress.parquet")
    assert set(prog.episode_index) == {2, 3, 4}  # demos are not scored unless score_demos=true


def test_rerun_reads_the_score_cache(first_run, tiny_data):
    tmp, _ = first_run
    cache_files = sorted((tmp / "data" / "score_cache" / "privileged").rglob("rollouts/*.json"))
    assert len(cache_files) == 3
    before = [f.stat().st_mtime_ns for f in cache_files]
    proc = _run(tiny_data, tmp, "run2", "curation=privileged_stage")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert [f.stat().st_mtime_ns for f in cache_files] == before
    summary = json.loads((tmp / "run2" / "curate" / "summary.json").read_text())
    assert summary["rule"] == "stage" and len(summary["per_bin"]) == 8


def test_changed_scorer_settings_rescore(first_run, tiny_data):
    tmp, _ = first_run
    proc = _run(tiny_data, tmp, "run3", "+curation.scorer.params.lift_height=0.08")
    assert proc.returncode == 0, proc.stderr[-3000:]
    keys = [p for p in (tmp / "data" / "score_cache" / "privileged").iterdir() if p.is_dir()]
    assert len(keys) == 2


def test_vanilla_without_scorer_keeps_everything(first_run, tiny_data):
    tmp, _ = first_run
    proc = _run(tiny_data, tmp, "run4", "curation=vanilla", "curation.scorer.name=none")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp / "run4" / "curate" / "summary.json").read_text())
    assert summary["retained_ratio"] == 1.0


def test_bad_dataset_root_is_a_clear_error(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            str(REPO_ROOT / "train.py"),
            "dataset=lerobot",
            f"dataset.datasets.0.root={tmp_path}/x",
            f"hydra.run.dir={tmp_path / 'run'}",
            f"paths.data_dir={tmp_path}",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "error: dataset rollouts: no LeRobot dataset at" in proc.stderr
    assert "Traceback" not in proc.stderr
