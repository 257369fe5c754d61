"""What the evaluators read from a training run: complete checkpoints, the steps to evaluate, the ratio."""

import json
from types import SimpleNamespace

import pytest

from sim_eval.run_files import checkpoints_dir, curated_dir, finished_checkpoints, retained_ratio


def _ckpt(root, step, complete=True):
    d = root / "train" / "checkpoints" / str(step) / "pretrained_model"
    d.mkdir(parents=True)
    if complete:
        (d / "config.json").write_text("{}")


def test_only_complete_numbered_checkpoints_count(tmp_path):
    _ckpt(tmp_path, 100)
    _ckpt(tmp_path, 200, complete=False)
    (tmp_path / "train" / "checkpoints" / "last").mkdir()
    found = finished_checkpoints(tmp_path / "train" / "checkpoints")
    assert found == {100: tmp_path / "train" / "checkpoints" / "100" / "pretrained_model"}


def test_checkpoints_come_from_the_run_or_from_eval_from_run(tmp_path):
    cfg = SimpleNamespace(eval=SimpleNamespace(from_run=None), curate=SimpleNamespace(from_run=None))
    with pytest.raises(FileNotFoundError, match="eval.from_run"):
        checkpoints_dir(cfg, tmp_path)
    other = tmp_path / "other"
    _ckpt(other, 5)
    cfg.eval.from_run = str(other)
    assert checkpoints_dir(cfg, tmp_path) == other / "train" / "checkpoints"


def test_retained_ratio_is_read_from_the_curated_run(tmp_path):
    cfg = SimpleNamespace(curate=SimpleNamespace(from_run=None))
    assert retained_ratio(curated_dir(cfg, tmp_path)) is None
    src = tmp_path / "curated"
    (src / "curate").mkdir(parents=True)
    (src / "curate" / "summary.json").write_text(json.dumps({"retained_ratio": 0.42}))
    cfg.curate.from_run = str(src)
    assert retained_ratio(curated_dir(cfg, tmp_path)) == 0.42
