"""The whole chain, curate -> train -> evaluate, through ``python train.py`` on tiny fixture data, with the
evaluation in the real ManiSkill scene; then evaluate alone resumes from the finished results."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from factories import datasets_override

from ars.common.config import REPO_ROOT

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def _train(tiny_data, tmp_path, run, *extra):
    datasets = datasets_override(tiny_data["demos"], tiny_data["rollouts"])
    args = [
        sys.executable,
        str(REPO_ROOT / "train.py"),
        "dataset=lerobot",
        "policy=act_small",
        datasets,
        "dataset.build.image_size=64",
        f"paths.data_dir={tmp_path / 'data'}",
        f"hydra.run.dir={tmp_path / run}",
        "curation.horizon=5",
        "progress_bars=false",
        "train.steps=2",
        "train.save_every=1",
        "train.batch_size=4",
        "policy.params.dim_model=32",
        "policy.params.dim_feedforward=64",
        "eval.n_episodes=2",
        "eval.max_steps=4",
        "eval.n_videos=1",
        *extra,
    ]
    return subprocess.run(args, capture_output=True, text=True, cwd=tmp_path)


@pytest.mark.ray  # its evaluation runs again on a local Ray
def test_curate_train_evaluate_then_evaluate_alone_resumes(tiny_data, tmp_path):
    proc = _train(tiny_data, tmp_path, "run", "stages=[curate,train,evaluate]")
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = tmp_path / "run"
    report = json.loads((run / "report.json").read_text())
    assert list(report["stages"]) == ["curate", "train", "evaluate", "vanilla baseline"]
    ev = report["stages"]["evaluate"]
    base = report["stages"]["vanilla baseline"]  # baseline=vanilla (the default): same states, every chunk
    assert [r["step"] for r in base["checkpoints"]] == [1, 2]
    vanilla = json.loads((run / "baseline_vanilla" / "evaluate" / "results" / "000002.json").read_text())
    curated = json.loads((run / "evaluate" / "results" / "000002.json").read_text())
    assert [e["seed"] for e in vanilla["episodes_detail"]] == [e["seed"] for e in curated["episodes_detail"]]
    import pandas as pd

    assert pd.read_parquet(run / "baseline_vanilla" / "curate" / "selection.parquet")["kept"].all()
    assert "vanilla success" in (run / "report.md").read_text()
    assert [c["step"] for c in ev["checkpoints"]] == [1, 2]
    assert all(c["episodes"] == 2 for c in ev["checkpoints"]) and ev["best"]["step"] in (1, 2)
    assert len(ev["videos"]) == 2 and all(
        (run / "evaluate" / "videos" / v.split("/")[-1]).stat().st_size > 0 for v in ev["videos"]
    )
    md = (run / "report.md").read_text()
    assert "## train" in md and "training loss" in md and "Best checkpoint" in md
    assert (run / "train" / "checkpoints" / "000002" / "pretrained_model" / "model.safetensors").is_file()
    assert "evaluate: best checkpoint step" in proc.stdout

    result = run / "evaluate" / "results" / "000001.json"
    before = result.stat().st_mtime_ns
    again = _train(tiny_data, tmp_path, "run", "stages=[evaluate]", f"eval.from_run={run}")
    assert again.returncode == 0, again.stderr[-3000:]
    assert result.stat().st_mtime_ns == before  # finished checkpoints are not evaluated twice
    merged = json.loads((run / "report.json").read_text())["stages"]
    assert list(merged)[:3] == ["curate", "train", "evaluate"] and merged["evaluate"]["best"] == ev["best"]

    _evaluate_on_ray_matches_local(tiny_data, tmp_path, run)
    _evaluate_in_processes_matches_local(tiny_data, tmp_path, run)

    # Other evaluation states never reuse finished results or episodes.
    third = _train(
        tiny_data, tmp_path, "run", "stages=[evaluate]", f"eval.from_run={run}", "eval.n_episodes=3"
    )
    assert third.returncode == 0, third.stderr[-3000:]
    assert json.loads(result.read_text())["episodes"] == 3


def _evaluate_in_processes_matches_local(tiny_data, tmp_path, run):
    """eval.workers=2 (two spawned processes, a block per state) gives every checkpoint's episodes of the
    evaluation in this process, episode by episode, and its timing counts every episode."""
    proc = _train(
        tiny_data,
        tmp_path,
        "proc_run",
        "stages=[evaluate]",
        f"eval.from_run={run}",
        "eval.workers=2",
        "eval.block=1",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    keys = ("state", "seed", "success", "steps", "video")
    for step in ("000001", "000002"):
        local = json.loads((run / "evaluate" / "results" / f"{step}.json").read_text())
        mine = json.loads((tmp_path / "proc_run" / "evaluate" / "results" / f"{step}.json").read_text())
        strip = [{k: e[k] for k in keys if k != "video"} for e in mine["episodes_detail"]]
        assert strip == [{k: e[k] for k in keys if k != "video"} for e in local["episodes_detail"]]
        assert mine["timing"]["episodes"] == len(local["episodes_detail"])
    assert len(list((tmp_path / "proc_run" / "evaluate" / "videos").glob("*.mp4"))) == 2


def _evaluate_on_ray_matches_local(tiny_data, tmp_path, run):
    """eval.executor=ray (a local Ray, 2 actors, a block per state) on a copy of the run's checkpoints in
    which step 1 is corrupt: step 2's episodes are those of the local evaluation (an episode already
    finished is not run again), step 1 is named with its worker and gets no result file."""
    import shutil

    src = tmp_path / "copy"
    shutil.copytree(run / "train" / "checkpoints", src / "train" / "checkpoints")
    (src / "train" / "checkpoints" / "000001" / "pretrained_model" / "model.safetensors").write_bytes(b"bad")
    local = json.loads((run / "evaluate" / "results" / "000002.json").read_text())
    episodes = next((run / "evaluate" / "episodes").glob("000002_*"))
    shutil.copytree(episodes, tmp_path / "ray_run" / "evaluate" / "episodes" / episodes.name)
    first = tmp_path / "ray_run" / "evaluate" / "episodes" / episodes.name / "state_000000.json"
    before = first.stat().st_mtime_ns
    first.with_name("state_000001.json").unlink()  # one episode to run: state 1
    proc = _train(
        tiny_data,
        tmp_path,
        "ray_run",
        "stages=[evaluate]",
        f"eval.from_run={src}",
        "eval.executor=ray",
        "ray.eval.actors=2",
        "ray.local_cpus=2",
        "eval.block=1",
    )
    assert proc.returncode == 2, proc.stderr[-3000:]
    assert "1 of 2 checkpoint(s) could not be evaluated: step 1: cannot load" in proc.stderr
    assert "000001/pretrained_model" in proc.stderr and "(worker " in proc.stderr
    out = tmp_path / "ray_run" / "evaluate"
    assert not (out / "results" / "000001.json").exists()
    ray = json.loads((out / "results" / "000002.json").read_text())
    keys = ("state", "seed", "success", "steps")
    assert [{k: e[k] for k in keys} for e in ray["episodes_detail"]] == [
        {k: e[k] for k in keys} for e in local["episodes_detail"]
    ]
    assert first.stat().st_mtime_ns == before and ray["timing"]["episodes"] == 1


def test_train_alone_needs_an_earlier_curation(tiny_data, tmp_path):
    proc = _train(tiny_data, tmp_path, "run", "stages=[train]")
    assert proc.returncode == 2
    assert "curate.from_run" in proc.stderr


def test_default_ratio_without_demos_names_the_key(tiny_data, tmp_path):
    proc = _train(
        tiny_data,
        tmp_path,
        "run",
        "stages=[curate,train]",
        f"dataset.datasets=[{{name: rollouts, repo_id: test/rollouts, root: '{tiny_data['rollouts']}'}}]",
    )
    assert proc.returncode == 2
    assert "train.ratio.demo=1 but the curation kept no demo chunks" in proc.stderr
    assert "train.ratio.demo=0" in proc.stderr
