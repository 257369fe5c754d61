"""Candidate chunks of one episode: starts t with their p_t and Δ_t = p_{t+H} − p_t
(`eq:progress-chunk-score`), in floats and, when the curve has them, in integer points."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ars.data.curve import Curve


@dataclass(frozen=True)
class Candidates:
    """Chunk starts of one episode. frames: int (N,); p: float (N,) p_t; delta: float (N,) Δ_t;
    p_points, delta_points: int (N,) or None when the curve has no points."""

    frames: np.ndarray
    p: np.ndarray
    delta: np.ndarray
    p_points: np.ndarray | None
    delta_points: np.ndarray | None


def chunk_starts(last_frame: int, horizon: int, include_tail: bool = False) -> np.ndarray:
    """Candidate starts t (int64): t + H <= T, or with include_tail every t < T."""
    stop = last_frame if include_tail else last_frame - horizon + 1
    return np.arange(max(stop, 0), dtype=np.int64)


def candidates(curve: Curve, horizon: int, include_tail: bool = False) -> Candidates:
    """Candidate chunk starts: t with t + H <= T, or with include_tail every t < T (t + H clipped to T).

    A single-frame episode (T = 0) has no candidates; an episode shorter than H has none unless include_tail.
    """
    last = curve.last_frame
    frames = chunk_starts(last, horizon, include_tail)
    ends = np.minimum(frames + horizon, last)
    p = curve.progress[frames]
    delta = curve.progress[ends] - p
    if curve.points is None:
        return Candidates(frames, p, delta, None, None)
    pp = curve.points[frames]
    return Candidates(frames, p, delta, pp, curve.points[ends] - pp)


def zero_kept(d: np.ndarray) -> np.ndarray:
    """I_t of the zero rule (bool (N,)): Δ_t > 0, for Δ_t (N,) in points when the rollouts have them."""
    return d > 0
