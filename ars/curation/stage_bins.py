"""The stage rule (`sec:progress-guided-policy-learning`): B equal-width bins of p_t, the top round(α·n)
chunks by Δ_t kept within each bin, ties broken by (episode_index, frame_index). Works on a whole
:class:`ars.curation.chunk_pool.ChunkPool` at once: one grouping of the chunks by bin, then one partial
partition per bin to find its threshold, no full sort by Δ_t."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ars.curation.chunk_pool import ChunkPool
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


def by_bin(k: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows grouped by bin: (rows, bounds) with rows int64 (N,) and bounds int64 (bins + 1,), so that bin b
    holds ``rows[bounds[b]:bounds[b + 1]]``, in ascending row order (a stable sort of k, int (N,) in
    [0, bins))."""
    small = np.int16 if bins <= np.iinfo(np.int16).max else np.int64  # 16-bit keys take numpy's radix sort
    rows = np.argsort(k.astype(small), kind="stable")
    bounds = np.concatenate([[0], np.cumsum(np.bincount(k, minlength=bins))]).astype(np.int64)
    return rows, bounds


def top_by_delta(d: np.ndarray, m: int) -> np.ndarray:
    """Mask (n,) of the m largest of d (n,), ties at the m-th value taken in position order.

    The same set as the first m of a stable sort on −d: every value above the m-th largest, then the
    earliest of the values equal to it.
    """
    n = d.size
    if m >= n:
        return np.ones(n, dtype=bool)
    if m <= 0:
        return np.zeros(n, dtype=bool)
    t = np.partition(d, n - m)[n - m]  # the m-th largest value
    mask = d > t
    ties = np.flatnonzero(d == t)
    mask[ties[: m - int(mask.sum())]] = True
    return mask


def stage_kept(pool: ChunkPool, rule: RuleConfig, scale: int | None) -> tuple[np.ndarray, list[dict]]:
    """I_t (bool (N,)) over ``pool`` (in (episode, frame) order) and the per-bin report: top round(α·n) by
    Δ_t within each bin of p_t, ties by (episode_index, frame_index) ascending; with ``scale`` bins and Δ_t
    are taken in integer points (``pool.points``, ``pool.d``)."""
    k = bin_index(pool.progress, rule.bins, pool.points if scale else None, scale)
    rows, bounds = by_bin(k, rule.bins)
    kept = np.zeros(len(pool), dtype=bool)
    report = []
    for b in range(rule.bins):
        idx = rows[bounds[b] : bounds[b + 1]]  # already in (episode, frame) order
        d = pool.d[idx]
        n = idx.size
        chosen = top_by_delta(d, keep_count(rule.alpha, n))
        if rule.require_positive:
            chosen &= d > 0
        kept[idx[chosen]] = True
        thr = None
        tied_dropped = 0
        picked = d[chosen]
        if picked.size:
            t = picked.min()
            thr = int(t) if scale else float(t)
            # Chunks with Δ equal to the threshold that the tie-break left out: with ties, neither
            # Δ > threshold nor Δ >= threshold reproduces the selection on its own.
            tied_dropped = int(np.sum(d == t) - np.sum(picked == t))
        report.append(
            {
                "bin": b,
                "low": b / rule.bins,
                "high": (b + 1) / rule.bins,
                "candidates": int(n),
                "kept": int(picked.size),
                "threshold": thr,
                "tied_dropped": tied_dropped,
            }
        )
    return kept, report
