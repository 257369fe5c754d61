"""Candidate chunks of many episodes at once, as flat arrays (one entry per chunk start).

The per-episode definition lives in :func:`ars.curation.candidates.candidates`; this module computes the
same starts t, p_t and Δ_t = p_{t+H} − p_t (`eq:progress-chunk-score`) for all episodes with a handful of
numpy operations on the concatenated curves, so selecting among millions of chunks costs no Python loop
per chunk and no table per episode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ars.data.curve import Curve


@dataclass(frozen=True)
class ChunkPool:
    """Candidate chunks of several episodes; every array has length N (one entry per chunk).

    Attributes:
        episode: int64 (N,) episode_index of the chunk.
        frame: int64 (N,) chunk start t (original frame index).
        progress: float64 (N,) p_t in [0, 1]; NaN for episodes without progress.
        delta: float64 (N,) Δ_t as written to the selection table (Δ_points / scale in points mode); NaN
            without progress.
        d: (N,) Δ_t in the rule's units: int64 points in points mode, else float64 (NaN without progress).
        points: int64 (N,) p_t in points in points mode, else None.
        segment: int64 (N,) position, in ``outcomes``, of the episode entry the chunk comes from.
        outcomes: one outcome (True, False or None) per episode entry, in the order the entries were given
            to the pool (``segment`` indexes it).
    """

    episode: np.ndarray
    frame: np.ndarray
    progress: np.ndarray
    delta: np.ndarray
    d: np.ndarray
    points: np.ndarray | None
    segment: np.ndarray
    outcomes: tuple

    def __len__(self) -> int:
        return int(self.frame.size)


@dataclass(frozen=True)
class _Starts:
    """Chunk starts of several episodes: seg, frame, end are int64 (N,); end = min(t + H, T)."""

    seg: np.ndarray
    frame: np.ndarray
    end: np.ndarray


def _starts(last_frames: np.ndarray, horizon: int, include_tail: bool) -> _Starts:
    """Starts t of every episode, in episode-entry order and t ascending, as
    :func:`ars.curation.candidates.chunk_starts` gives them for each last frame T (int64 (E,))."""
    last = np.asarray(last_frames, dtype=np.int64)
    counts = np.maximum(last if include_tail else last - horizon + 1, 0)
    seg = np.repeat(np.arange(last.size, dtype=np.int64), counts)
    first = np.cumsum(counts) - counts  # row of each entry's first start
    frame = np.arange(seg.size, dtype=np.int64) - first[seg]
    return _Starts(seg, frame, np.minimum(frame + horizon, last[seg]))


def _offsets(sizes: list[int]) -> np.ndarray:
    """Start of each curve in the concatenation of curves of these sizes (int64 (E,))."""
    return np.concatenate([[0], np.cumsum(sizes[:-1], dtype=np.int64)]).astype(np.int64)


def scored_pool(curves: list[Curve], horizon: int, include_tail: bool, scale: int | None) -> ChunkPool:
    """Chunks of ``curves`` in input order (t ascending within each curve).

    With ``scale`` (points mode: every curve has points out of ``scale``) Δ_t and p_t are also taken in
    integer points and ``delta`` is Δ_points / scale; without it Δ_t is the float difference.
    """
    if not curves:
        return empty_pool(points=scale is not None)
    s = _starts(np.array([c.last_frame for c in curves], dtype=np.int64), horizon, include_tail)
    base = _offsets([c.progress.size for c in curves])[s.seg]
    start, end = base + s.frame, base + s.end
    flat = np.concatenate([c.progress for c in curves])
    p = flat[start]
    episodes = np.array([c.episode_index for c in curves], dtype=np.int64)
    outcomes = tuple(c.outcome for c in curves)
    if scale is None:
        delta = flat[end] - p
        return ChunkPool(episodes[s.seg], s.frame, p, delta, delta, None, s.seg, outcomes)
    pts = np.concatenate([c.points for c in curves])
    pp = pts[start]
    d = pts[end] - pp
    return ChunkPool(episodes[s.seg], s.frame, p, d / scale, d, pp, s.seg, outcomes)


def unscored_pool(
    entries: list[tuple[int, int, bool | None]], horizon: int, include_tail: bool, points: bool
) -> ChunkPool:
    """Chunks of episodes without progress: (episode_index, last_frame, outcome) each; p_t and Δ_t NaN,
    p_t in points 0 when ``points`` (so the pool can join a points-mode pool)."""
    if not entries:
        return empty_pool(points)
    s = _starts(np.array([e[1] for e in entries], dtype=np.int64), horizon, include_tail)
    episodes = np.array([e[0] for e in entries], dtype=np.int64)
    nan = np.full(s.frame.size, np.nan)
    pp = np.zeros(s.frame.size, np.int64) if points else None
    return ChunkPool(episodes[s.seg], s.frame, nan, nan, nan, pp, s.seg, tuple(e[2] for e in entries))


def empty_pool(points: bool = False) -> ChunkPool:
    """A pool with no chunks."""
    i, f = np.zeros(0, np.int64), np.zeros(0, np.float64)
    return ChunkPool(i, i, f, f, i if points else f, i if points else None, i, ())


def join(a: ChunkPool, b: ChunkPool) -> ChunkPool:
    """``a``'s chunks followed by ``b``'s; ``b``'s segments are renumbered after ``a``'s outcomes."""
    if not len(b) and not b.outcomes:
        return a
    if not len(a) and not a.outcomes:
        return b
    points = None if a.points is None or b.points is None else np.concatenate([a.points, b.points])
    return ChunkPool(
        np.concatenate([a.episode, b.episode]),
        np.concatenate([a.frame, b.frame]),
        np.concatenate([a.progress, b.progress]),
        np.concatenate([a.delta, b.delta]),
        np.concatenate([a.d, b.d]),
        points,
        np.concatenate([a.segment, b.segment + len(a.outcomes)]),
        a.outcomes + b.outcomes,
    )


def rollout_pool(
    curves: list[Curve],
    unscored: list[tuple[int, int, bool | None]],
    horizon: int,
    include_tail: bool,
    scale: int | None,
) -> ChunkPool:
    """Rollout candidates of scored ``curves`` and ``unscored`` entries (episode_index, last_frame,
    outcome), in (episode_index, frame_index) order as :func:`sorted_by_episode_frame` defines it.

    The episodes are put in order before their chunks are made (a stable sort, so repeated episode indices
    keep their input order); the chunks then need sorting only when an episode index repeats.
    """
    curves = sorted(curves, key=lambda c: c.episode_index)
    unscored = sorted(unscored, key=lambda e: e[0])
    scored = scored_pool(curves, horizon, include_tail, scale)
    pool = join(scored, unscored_pool(unscored, horizon, include_tail, scale is not None))
    episodes = np.array([c.episode_index for c in curves] + [e[0] for e in unscored], dtype=np.int64)
    if np.all(episodes[1:] > episodes[:-1]):  # one entry per episode, in order: chunks already sorted
        return pool
    return sorted_by_episode_frame(pool)


def demo_pool(
    curves: list[Curve], unscored: list[tuple[int, int]], horizon: int, include_tail: bool
) -> ChunkPool:
    """Demo candidates in input order: scored demo ``curves`` (Δ_t in floats) then ``unscored`` demos
    (episode_index, last_frame), whose p_t and Δ_t are NaN."""
    missing = unscored_pool([(ep, last, None) for ep, last in unscored], horizon, include_tail, False)
    return join(scored_pool(curves, horizon, include_tail, None), missing)


def sorted_by_episode_frame(pool: ChunkPool) -> ChunkPool:
    """The chunks in (episode_index, frame_index) order; a stable sort, so chunks with equal keys (two
    entries of one episode) keep their input order."""
    return take(pool, np.lexsort((pool.frame, pool.episode)))  # stable; the last key is the primary one


def take(pool: ChunkPool, rows: np.ndarray) -> ChunkPool:
    """The chunks at ``rows`` (int (M,)), in that order."""
    return ChunkPool(
        pool.episode[rows],
        pool.frame[rows],
        pool.progress[rows],
        pool.delta[rows],
        pool.d[rows],
        None if pool.points is None else pool.points[rows],
        pool.segment[rows],
        pool.outcomes,
    )
