"""The token estimate of an ARS run printed by ``python -m ars.score dry_run=true`` (no request is sent)."""

from __future__ import annotations

from typing import Any

from ars.harness.settings import HarnessSettings
from ars.scoring.run_config import open_catalog, scorer_params
from ars.vlm.config import VLMConfig
from ars.vlm.run_estimate import estimate_run_tokens


def estimate(cfg: Any) -> str:
    """The dry-run line for an ARS run (``run_estimate``), with a warning above ``vlm.token_budget``."""
    est, vlm = run_estimate(cfg)
    if est is None:
        return "estimate: nothing to score"
    line = est.summary()
    if vlm.token_budget is not None and est.total_tokens > vlm.token_budget:
        line += f"\nWARNING: above vlm.token_budget={vlm.token_budget:,}; the run will stop when it is spent"
    return line


def run_estimate(cfg: Any) -> tuple[Any, VLMConfig]:
    """(the ``RunEstimate`` of an ARS run, or None with nothing to score; the endpoint config): episodes x
    the paper's mean queries per trajectory (24.9 on LIBERO-Long, ``tab:ars-agent-usage``), one new image
    per query, the opening video re-sent."""

    params = scorer_params(cfg)
    vlm = VLMConfig.from_dict({k: v for k, v in params["vlm"].items() if k != "name"})
    h = HarnessSettings(**(params.get("harness") or {}))
    cat = open_catalog(cfg)
    keys = cat.keys()
    trajs = [cat.open(k) for k in keys]
    rollouts = [t for t in trajs if cfg.curation.score_demos or t.source == "rollout"]
    if not rollouts:
        return None, vlm
    mean_frames = sum(t.n_frames for t in rollouts) / len(rollouts)
    size = rollouts[0].size
    side = h.clip_max_side
    scale = min(1.0, side / max(size))
    est = estimate_run_tokens(
        len(rollouts),
        25,
        1,
        (max(1, round(size[0] * scale)), max(1, round(size[1] * scale))),
        1500,
        fixed_images=int(min(mean_frames, h.initial_video_max_frames)),
        family=vlm.token_family,
        min_pixels=vlm.min_pixels,
        max_pixels=vlm.max_pixels,
    )
    return est, vlm
