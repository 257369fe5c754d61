"""Chunk-selection rules over progress curves (`sec:progress-guided-policy-learning`).

For a chunk starting at t with horizon H, Δ_t = p_{t+H} − p_t (`eq:progress-chunk-score`); a rule decides
I_t ∈ {0, 1} (`eq:progress-chunk-weight`). Rules apply to rollout candidates; demo chunks are always kept.
When every rollout curve carries integer points, Δ_t, bins and ties are computed in integers.
``random_keep`` is a control, not a curation rule: it keeps a seeded uniform subset of the candidates, by
default as large as the zero rule's, so "less data" can be told apart from "better data".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ars.curation.candidates import zero_kept
from ars.curation.chunk_pool import ChunkPool, demo_pool, rollout_pool
from ars.curation.random_keep import random_kept, random_report
from ars.curation.rule_config import RULES, RuleConfig, RuleError
from ars.curation.stage_bins import stage_kept
from ars.data.curve import Curve

SELECTION_COLUMNS = ["episode_index", "frame_index", "progress", "delta", "kept", "source"]


@dataclass
class RuleOutcome:
    """What a rule decided: I_t per candidate chunk (N,) bool, and its report entries (stage bins,
    random subset) for the summary."""

    kept: np.ndarray
    bins: dict | None = None
    random: dict | None = None


def none_rule(roll: ChunkPool, rule: RuleConfig, scale: int | None) -> RuleOutcome:
    """Keep every candidate (vanilla BC)."""
    return RuleOutcome(np.ones(len(roll), dtype=bool))


def zero_rule(roll: ChunkPool, rule: RuleConfig, scale: int | None) -> RuleOutcome:
    """Keep the chunks whose progress rises (Δ_t > 0, `eq:progress-chunk-weight`)."""
    return RuleOutcome(zero_kept(roll.d))


def random_keep_rule(roll: ChunkPool, rule: RuleConfig, scale: int | None) -> RuleOutcome:
    """Keep a seeded uniform subset (the control of ``random_keep``)."""
    kept, report = random_kept(roll.d, rule)
    return RuleOutcome(kept, random=report)


def success_only_rule(roll: ChunkPool, rule: RuleConfig, scale: int | None) -> RuleOutcome:
    """Keep every chunk of the successful rollouts."""
    return RuleOutcome(_success_kept(roll))


def stage_rule(roll: ChunkPool, rule: RuleConfig, scale: int | None) -> RuleOutcome:
    """Keep the top α of each of B progress bins (the real-robot protocol, `sec:realrobot`)."""
    kept, bins = stage_kept(roll, rule, scale)
    return RuleOutcome(kept, bins=bins)


@dataclass
class Selection:
    """Result of a rule: the per-candidate table (SELECTION_COLUMNS) and the summary dict."""

    table: pd.DataFrame
    summary: dict


def select(
    curves: list[Curve],
    rule: RuleConfig,
    demo_episodes: list[tuple[int, int]] | None = None,
    failed_episodes: list[int] | None = None,
    unscored_rollouts: list[tuple[int, int, bool | None]] | None = None,
) -> Selection:
    """Apply ``rule`` to the rollout curves; keep every demo chunk.

    Args:
        curves: scored curves. Rollout curves are judged by the rule; demo curves (scored with
            score_demos=true) are kept whole, with their progress recorded.
        demo_episodes: (episode_index, last_frame) of demo episodes that were not scored; all their
            candidate chunks are kept with NaN progress and delta.
        failed_episodes: rollout episodes whose scorer failed; left out of the pool and counted.
        unscored_rollouts: (episode_index, last_frame, outcome) of rollouts with no progress (scorer
            ``none``); only rules ``none`` and ``success_only`` can judge them.

    Returns:
        Selection with one row per candidate chunk (rollouts in (episode_index, frame_index) order, then
        demos in input order) and a summary holding ``retained_ratio`` (micro-averaged over rollout
        candidates; None when there are none) and ``rule``.
    """
    rollouts = [c for c in curves if c.source == "rollout"]
    demos = [c for c in curves if c.source == "demo"]
    use_points = bool(rollouts) and all(c.points is not None for c in rollouts)
    scales = {c.scale for c in rollouts if c.points is not None}
    if use_points and len(scales) != 1:
        raise RuleError(f"rollout curves mix point scales {sorted(scales)}; one scorer per selection")
    scale = scales.pop() if use_points else None
    if unscored_rollouts and rule.name not in ("none", "success_only"):
        raise RuleError(
            f"rule={rule.name} needs progress; the scorer 'none' only works with rules none, success_only"
        )
    roll = rollout_pool(rollouts, unscored_rollouts or [], rule.horizon, rule.include_tail, scale)
    kept = np.zeros(len(roll), dtype=bool)
    bins_report = None
    report_random = random_report(rule, None)
    if len(roll):
        outcome = RULES.get(rule.name)(roll, rule, scale)
        kept, bins_report = outcome.kept, outcome.bins
        if outcome.random is not None:
            report_random = outcome.random
    demo = demo_pool(demos, demo_episodes or [], rule.horizon, rule.include_tail)
    summary = _summary(
        roll,
        kept,
        demo,
        rule,
        bins_report,
        failed_episodes or [],
        scale,
        bool(unscored_rollouts),
        report_random,
    )
    return Selection(table=_table(roll, kept, demo), summary=summary)


def _success_kept(roll: ChunkPool) -> np.ndarray:
    """I_t of success_only: the outcome of each chunk's episode; every episode with chunks needs one."""
    known = np.array([not pd.isna(o) for o in roll.outcomes], dtype=bool)
    missing = sorted(set(roll.episode[~known[roll.segment]].tolist()))
    if missing:
        raise RuleError(
            f"rule=success_only needs an outcome label for every rollout; episodes without one: "
            f"{missing[:10]} (set dataset.outcome to a per-frame feature or a per-episode table)"
        )
    success = np.array([bool(o) for o in roll.outcomes], dtype=bool)
    return success[roll.segment]


def _table(roll: ChunkPool, kept: np.ndarray, demo: ChunkPool) -> pd.DataFrame:
    """The selection table (SELECTION_COLUMNS), built once: rollout rows, then demo rows (all kept)."""
    n = len(roll)
    source = np.empty(n + len(demo), dtype=object)
    source[:n] = "rollout"
    source[n:] = "demo"
    columns = {
        "episode_index": np.concatenate([roll.episode, demo.episode]),
        "frame_index": np.concatenate([roll.frame, demo.frame]),
        "progress": np.concatenate([roll.progress, demo.progress]),
        "delta": np.concatenate([roll.delta, demo.delta]),
        "kept": np.concatenate([kept, np.ones(len(demo), dtype=bool)]),
        "source": source,
    }
    return pd.DataFrame(columns, copy=False)


def _distinct_sorted(values: np.ndarray) -> int:
    """Number of distinct values of an array (N,) in which equal values are adjacent (sorted)."""
    return int(values.size and 1 + np.count_nonzero(values[1:] != values[:-1]))


def _summary(
    roll: ChunkPool,
    kept: np.ndarray,
    demo: ChunkPool,
    rule: RuleConfig,
    bins_report: list[dict] | None,
    failed: list[int],
    scale: int | None,
    unscored: bool,
    random_info: dict,
) -> dict:
    n = len(roll)
    n_kept = int(kept.sum()) if n else 0
    warnings = []
    if n == 0:
        warnings.append(
            "no rollout candidates: every rollout is shorter than the horizon, failed to score, or absent; "
            "retained_ratio is null"
        )
    return {
        "rule": rule.name,
        "horizon": rule.horizon,
        "bins": rule.bins if rule.name == "stage" else None,
        "alpha": rule.alpha if rule.name == "stage" else None,
        "require_positive": rule.require_positive if rule.name == "stage" else None,
        **random_info,
        "include_tail": rule.include_tail,
        "units": f"points/{scale}" if scale is not None else "float",
        "retained_ratio": (n_kept / n) if n else None,
        "rollout_candidates": n,
        "rollout_kept": n_kept,
        "rollout_episodes": _distinct_sorted(roll.episode),  # the pool is in episode order
        "zero_delta_fraction": float((roll.d == 0).mean()) if n and not unscored else None,
        "demo_chunks": len(demo),
        "demo_episodes": int(np.unique(demo.episode).size),
        "failed_episodes": sorted(int(e) for e in failed),
        "n_failed_episodes": len(failed),
        "per_bin": bins_report,
        "warnings": warnings,
    }
