"""The data step of ``train.py``: build the dataset the config names when the project generates it.

``dataset.build.kind=maniskill_demo`` is rendered ManiSkill data built on first use (seeded, resumable,
reused when its manifest matches); ``maniskill_benchmark`` is generated beforehand as its own step
(``python -m sim_eval.maniskill.benchmark_data``), so here it is only checked; ``none`` is the user's own
data. It runs before the curate stage, which only reads.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def build(cfg: Any) -> dict[str, str] | None:
    """Build (or reuse) the configured embedded dataset; returns its dataset roots, or None when the
    config builds nothing here. Raises FileNotFoundError naming the command for benchmark data."""
    b = cfg.dataset.build
    if b.kind == "maniskill_demo":
        from sim_eval.maniskill.generate import build_demo_data

        paths = build_demo_data(
            Path(b.out), b.n_demos, b.n_rollouts, b.seed, b.image_size, progress=cfg.progress_bars
        )
        return {k: str(v) for k, v in paths.items()}
    if b.kind == "maniskill_benchmark":
        from ars.scoring.run_config import require_built

        require_built(cfg)
    return None
