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

from ars.curation.candidates import candidates, chunk_starts, zero_kept
from ars.curation.random_keep import random_kept, random_report
from ars.curation.rule_config import RuleConfig, RuleError
from ars.curation.stage_bins import stage_kept
from ars.data.curve import Curve

SELECTION_COLUMNS = ["episode_index", "frame_index", "progress", "delta", "kept", "source"]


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
        Selection with one row per candidate chunk and a summary holding ``retained_ratio``
        (micro-averaged over rollout candidates; None when there are none) and ``rule``.
    """
    rollouts = [c for c in curves if c.source == "rollout"]
    demos = [c for c in curves if c.source == "demo"]
    use_points = bool(rollouts) and all(c.points is not None for c in rollouts)
    scales = {c.scale for c in rollouts if c.points is not None}
    if use_points and len(scales) != 1:
        raise RuleError(f"rollout curves mix point scales {sorted(scales)}; one scorer per selection")
    scale = scales.pop() if use_points else None

    parts: list[pd.DataFrame] = []
    for c in rollouts:
        cand = candidates(c, rule.horizon, rule.include_tail)
        d = cand.delta_points if use_points else cand.delta
        parts.append(
            pd.DataFrame(
                {
                    "episode_index": np.full(cand.frames.size, c.episode_index, dtype=np.int64),
                    "frame_index": cand.frames,
                    "progress": cand.p,
                    # In points mode Δ is written as Δ_points / scale so its sign always matches `kept`.
                    "delta": d / scale if use_points else d,
                    "kept": False,
                    "source": "rollout",
                    "_d": d,
                    "_pp": cand.p_points if use_points else np.zeros(cand.frames.size, np.int64),
                    "_outcome": c.outcome,
                }
            )
        )
    if unscored_rollouts and rule.name not in ("none", "success_only"):
        raise RuleError(
            f"rule={rule.name} needs progress; the scorer 'none' only works with rules none, success_only"
        )
    for ep, last, outcome in unscored_rollouts or []:
        frames = chunk_starts(last, rule.horizon, rule.include_tail)
        nan = np.full(frames.size, np.nan)
        parts.append(
            pd.DataFrame(
                {
                    "episode_index": np.full(frames.size, ep, dtype=np.int64),
                    "frame_index": frames,
                    "progress": nan,
                    "delta": nan,
                    "kept": False,
                    "source": "rollout",
                    "_d": nan,
                    "_pp": np.zeros(frames.size, np.int64),
                    "_outcome": outcome,
                }
            )
        )
    roll = pd.concat(parts, ignore_index=True) if parts else _empty(extra=True)
    bins_report = None
    report_random = random_report(rule, None)
    if len(roll):
        roll = roll.sort_values(["episode_index", "frame_index"], kind="stable").reset_index(drop=True)
        if rule.name == "none":
            roll["kept"] = True
        elif rule.name == "zero":
            roll["kept"] = zero_kept(roll)
        elif rule.name == "random_keep":
            kept, report_random = random_kept(roll, rule)
            roll["kept"] = kept
        elif rule.name == "success_only":
            missing = sorted(set(roll.loc[roll["_outcome"].isna(), "episode_index"]))
            if missing:
                raise RuleError(
                    f"rule=success_only needs an outcome label for every rollout; episodes without one: "
                    f"{missing[:10]} (set dataset.outcome to a per-frame feature or a per-episode table)"
                )
            roll["kept"] = roll["_outcome"].astype(bool).to_numpy()
        else:
            kept, bins_report = stage_kept(roll, rule, scale if use_points else None)
            roll["kept"] = kept

    demo_parts = [_demo_rows(c.episode_index, c, rule) for c in demos]
    demo_parts += [_demo_rows(ep, None, rule, last) for ep, last in (demo_episodes or [])]
    table = (
        pd.concat([roll[SELECTION_COLUMNS]] + [p for p in demo_parts if len(p)], ignore_index=True)
        if (len(roll) or demo_parts)
        else _empty()
    )
    table = table.astype({"episode_index": "int64", "frame_index": "int64", "kept": "bool"})
    summary = _summary(
        roll,
        table,
        rule,
        bins_report,
        failed_episodes or [],
        use_points,
        scale,
        bool(unscored_rollouts),
        report_random,
    )
    return Selection(table=table[SELECTION_COLUMNS], summary=summary)


def _demo_rows(episode: int, curve: Curve | None, rule: RuleConfig, last: int | None = None) -> pd.DataFrame:
    if curve is not None:
        cand = candidates(curve, rule.horizon, rule.include_tail)
        frames, p, delta = cand.frames, cand.p, cand.delta
    else:
        assert last is not None
        frames = chunk_starts(last, rule.horizon, rule.include_tail)
        p = delta = np.full(frames.size, np.nan)
    return pd.DataFrame(
        {
            "episode_index": np.full(frames.size, episode, dtype=np.int64),
            "frame_index": frames,
            "progress": p,
            "delta": delta,
            "kept": True,
            "source": "demo",
        }
    )


def _empty(extra: bool = False) -> pd.DataFrame:
    cols = {
        "episode_index": pd.Series(dtype="int64"),
        "frame_index": pd.Series(dtype="int64"),
        "progress": pd.Series(dtype="float64"),
        "delta": pd.Series(dtype="float64"),
        "kept": pd.Series(dtype="bool"),
        "source": pd.Series(dtype="object"),
    }
    if extra:
        cols |= {"_d": pd.Series(dtype="float64"), "_pp": pd.Series(dtype="int64"), "_outcome": pd.Series()}
    return pd.DataFrame(cols)


def _summary(
    roll: pd.DataFrame,
    table: pd.DataFrame,
    rule: RuleConfig,
    bins_report: list[dict] | None,
    failed: list[int],
    use_points: bool,
    scale: int | None,
    unscored: bool,
    random_info: dict,
) -> dict:
    n = len(roll)
    kept = int(roll["kept"].sum()) if n else 0
    warnings = []
    if n == 0:
        warnings.append(
            "no rollout candidates: every rollout is shorter than the horizon, failed to score, or absent; "
            "retained_ratio is null"
        )
    demo_rows = table[table["source"] == "demo"]
    return {
        "rule": rule.name,
        "horizon": rule.horizon,
        "bins": rule.bins if rule.name == "stage" else None,
        "alpha": rule.alpha if rule.name == "stage" else None,
        "require_positive": rule.require_positive if rule.name == "stage" else None,
        **random_info,
        "include_tail": rule.include_tail,
        "units": f"points/{scale}" if use_points else "float",
        "retained_ratio": (kept / n) if n else None,
        "rollout_candidates": n,
        "rollout_kept": kept,
        "rollout_episodes": int(roll["episode_index"].nunique()) if n else 0,
        "zero_delta_fraction": float((roll["_d"].to_numpy() == 0).mean()) if n and not unscored else None,
        "demo_chunks": int(len(demo_rows)),
        "demo_episodes": int(demo_rows["episode_index"].nunique()),
        "failed_episodes": sorted(int(e) for e in failed),
        "n_failed_episodes": len(failed),
        "per_bin": bins_report,
        "warnings": warnings,
    }
