"""The evaluation part of a run config, checked beyond its types (the evaluate stage's inputs).

``validate`` raises :class:`~ars.common.config.ConfigError` naming the key and what is accepted.
"""

from __future__ import annotations

from typing import Any

from ars.common.config import ConfigError, check_choice
from sim_eval.stage_evaluate import EVAL_KINDS
from sim_eval.stage_evaluate import validate as validate_kind


def validate(cfg: Any) -> None:
    """Check ``cfg.eval``; raise ConfigError naming the key."""
    e = cfg.eval
    check_choice("eval.kind", e.kind, EVAL_KINDS)
    check_choice("eval.checkpoints", e.checkpoints, ("all", "last"))
    check_choice("eval.executor", e.executor, ("local", "ray"))
    if e.executor == "ray":
        from ars.common.ray_cluster import validate_ray

        validate_ray(cfg.ray, "eval")
    validate_kind(cfg)
    for key in ("n_episodes", "max_steps", "block", "workers"):
        if e[key] < 1:
            raise ConfigError(f"eval.{key} must be >= 1, got {e[key]}")
    if e.n_videos < 0:
        raise ConfigError(f"eval.n_videos must be >= 0, got {e.n_videos}")
    if "train" not in cfg.stages and not e.from_run:
        raise ConfigError("stages without train need eval.from_run=PATH (a run directory with train/)")
