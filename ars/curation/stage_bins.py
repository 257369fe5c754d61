"""The stage rule (`sec:progress-guided-policy-learning`): B equal-width bins of p_t, the top round(α·n)
chunks by Δ_t kept within each bin. ``roll`` tables come from :func:`ars.curation.rules.select`: one row
per rollout candidate in (episode, frame) order, with ``progress`` (p_t), ``_d`` (Δ_t, in points when
``scale`` is set) and ``_pp`` (p_t in points)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pandas as pd

from ars.curation.rule_config import RuleConfig


def bin_index(
    p: np.ndarray, bins: int, points: np.ndarray | None = None, scale: int | None = None
) -> np.ndarray:
    """Bin k of each p_t for half-open bins [k/B, (k+1)/B), with p = 1 in the last bin.

    In points: k = floor(points * B / scale), computed in integers. In floats, k = floor(p * B) on the
    binary value of p: a decimal like 0.57 that floats cannot hold exactly may land in the bin below
    (exact for B a power of two, such as the default 8); integer scorers avoid this by writing points.
    """
    if points is not None:
        assert scale is not None
        k = (np.asarray(points, dtype=np.int64) * bins) // int(scale)
    else:
        k = np.floor(np.asarray(p, dtype=np.float64) * bins).astype(np.int64)
    return np.clip(k, 0, bins - 1)


def keep_count(alpha: float, n: int) -> int:
    """round(α·n), halves rounded up, computed exactly on the decimal value of α (0.3·10 is 3, 0.5·5 is 3)."""
    return int(Fraction(str(alpha)) * n + Fraction(1, 2))


def stage_kept(roll: pd.DataFrame, rule: RuleConfig, scale: int | None) -> tuple[np.ndarray, list[dict]]:
    """Top round(α·n) by Δ_t within each bin of p_t; ties by (episode_index, frame_index) ascending."""
    k = bin_index(roll["progress"].to_numpy(), rule.bins, roll["_pp"].to_numpy() if scale else None, scale)
    d = roll["_d"].to_numpy()
    kept = np.zeros(len(roll), dtype=bool)
    report = []
    for b in range(rule.bins):
        idx = np.flatnonzero(k == b)  # already in (episode, frame) order
        n = idx.size
        m = keep_count(rule.alpha, n)
        # Stable sort on -Δ keeps the (episode, frame) order among equal Δ.
        order = idx[np.argsort(-d[idx], kind="stable")] if n else idx
        chosen = order[:m]
        if rule.require_positive:
            chosen = chosen[d[chosen] > 0]
        kept[chosen] = True
        thr = None
        tied_dropped = 0
        if chosen.size:
            t = d[chosen].min()
            thr = int(t) if scale else float(t)
            # Chunks with Δ equal to the threshold that the tie-break left out: with ties, neither
            # Δ > threshold nor Δ >= threshold reproduces the selection on its own.
            tied_dropped = int(np.sum(d[idx] == t) - np.sum(d[chosen] == t))
        report.append(
            {
                "bin": b,
                "low": b / rule.bins,
                "high": (b + 1) / rule.bins,
                "candidates": int(n),
                "kept": int(chosen.size),
                "threshold": thr,
                "tied_dropped": tied_dropped,
            }
        )
    return kept, report
