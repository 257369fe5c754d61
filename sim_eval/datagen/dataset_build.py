"""The data step of ``train.py``: build the dataset the config names when the project generates it, and
render the camera frames a visual scorer needs when the data was simulated without them.

``dataset.build.kind=maniskill_demo`` is rendered ManiSkill data built on first use (seeded, resumable,
reused when its manifest matches); ``maniskill_benchmark`` is generated beforehand as its own step
(``python -m sim_eval.datagen.benchmark_data``), so here it is only checked, and when the chosen scorer
reads video (ARS, GVL, TOPReward) the episodes it will score are rendered once
(:mod:`sim_eval.datagen.frames_on_demand`) and the run reads those datasets from then on; ``none`` is
the user's own data. It runs before the curate stage, which only reads.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

log = logging.getLogger("ars_learn")


def build(cfg: Any) -> dict[str, str] | None:
    """Build (or reuse) the configured embedded dataset, render what a visual scorer needs, and point
    ``cfg.dataset.datasets[].root`` at the rendered copies; returns the dataset roots it built or
    rendered, or None when the config builds nothing here. Raises FileNotFoundError naming the command
    for benchmark data that is not generated."""
    b = cfg.dataset.build
    if b.kind == "maniskill_demo":
        from sim_eval.datagen.demo_data import build_demo_data

        paths = build_demo_data(
            Path(b.out), b.n_demos, b.n_rollouts, b.seed, b.image_size, progress=cfg.progress_bars
        )
        return {k: str(v) for k, v in paths.items()}
    if b.kind != "maniskill_benchmark":
        return None
    from ars.scoring.run_config import require_built

    require_built(cfg)
    kinds = _kinds_to_render(cfg)
    if not kinds:
        return None
    from sim_eval.datagen.frames_on_demand import ensure_rendered

    roots = ensure_rendered(
        Path(b.out), kinds, b.image_size, progress=cfg.progress_bars, log=log.info, workers=b.render_workers
    )
    done = {}
    for e in cfg.dataset.datasets:
        kind = _kind_of(cfg, e)
        if kind in roots:
            e.root = str(roots[kind])
            done[e.name] = e.root
    return done


def _kind_of(cfg: Any, entry: Any) -> str | None:
    """``rollout`` / ``expert`` for a dataset entry that is one of the benchmark data's folders."""
    from sim_eval.datagen.benchmark_data import KINDS

    out = Path(cfg.dataset.build.out).resolve()
    for kind, (folder, _) in KINDS.items():
        if Path(entry.root).resolve() == out / folder:
            return kind
    return None


def _kinds_to_render(cfg: Any) -> dict[str, int | None]:
    """kind -> episodes to render (None: all) for the datasets the scorer will read frames of: the rollouts,
    and the demos too with ``curation.score_demos``; the first ``dataset.max_episodes`` of each."""
    from ars.scoring.run_config import frames_needed

    if not frames_needed(cfg):
        return {}
    kinds: dict[str, int | None] = {}
    for e in cfg.dataset.datasets:
        if e.source == "rollout" or cfg.curation.score_demos:
            kind = _kind_of(cfg, e)
            if kind is not None:
                kinds[kind] = cfg.dataset.max_episodes
    return kinds
