"""What the evaluate stage and the sweeps read from a training run's directory (pure path logic + reads).

A run holds ``train/checkpoints/<step>/pretrained_model`` (the trainer renames a checkpoint into place only
when it is complete) and ``curate/summary.json`` (with the retained chunk ratio).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ars.common.errors import MissingInput


def checkpoints_dir(cfg: Any, run_dir: Path) -> Path:
    """``<run>/train/checkpoints`` of this run, or of ``eval.from_run``; FileNotFoundError when empty."""
    src = Path(cfg.eval.from_run) if cfg.eval.from_run else Path(run_dir)
    d = src / "train" / "checkpoints"
    if not d.is_dir() or not any(p.is_dir() for p in d.iterdir()):
        raise MissingInput(f"no checkpoints in {d}; run the train stage first or set eval.from_run=<run dir>")
    return d


def finished_checkpoints(ckdir: Path) -> dict[int, Path]:
    """{step: pretrained_model folder} of a run's complete checkpoints (``<step>/pretrained_model`` with
    its config.json)."""
    return {
        int(p.name): p / "pretrained_model"
        for p in Path(ckdir).iterdir()
        if p.name.isdigit() and (p / "pretrained_model" / "config.json").is_file()
    }


def checkpoint_steps(steps: list[int], every: int, which: str) -> list[int]:
    """The steps to evaluate: multiples of ``every`` plus the last (``which=all``), or the last only."""
    if not steps:
        return []
    last = max(steps)
    if which == "last":
        return [last]
    return sorted({s for s in steps if s % every == 0} | {last})


def curated_dir(cfg: Any, run_dir: Path) -> Path:
    """The run whose ``curate/`` this run trained on: ``curate.from_run`` or the run itself."""
    return Path(cfg.curate.from_run) if cfg.curate.from_run else Path(run_dir)


def retained_ratio(run_dir: Path) -> float | None:
    """The run's retained chunk ratio from ``<run>/curate/summary.json`` (None when absent)."""
    summary = Path(run_dir) / "curate" / "summary.json"
    return json.loads(summary.read_text()).get("retained_ratio") if summary.is_file() else None
