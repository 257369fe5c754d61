"""Per-episode progress curves: native predictions and their dense (per-frame) form.

Units: ``progress`` is a float in [0, 1]. A scorer with integer native outputs (ARS: points 0..1000)
also carries ``points`` and the ``scale`` they are out of; curation then works in integers.
Frames are original indices 0..T of the episode.
"""

from __future__ import annotations

from ars.common.errors import ArsError

from dataclasses import dataclass

import numpy as np


class CurveError(ArsError, ValueError):
    """A progress curve that cannot be used; the message names the episode and the problem."""


@dataclass(frozen=True)
class Curve:
    """Dense progress of one episode over frames 0..T.

    Attributes:
        episode_index: the episode this curve belongs to.
        progress: float array (T+1,), values in [0, 1].
        points: int64 array (T+1,) of native integer points, or None for float-valued scorers.
        scale: what ``points`` are out of (1000 for ARS); None when ``points`` is None.
        source: "demo" or "rollout".
        outcome: True (success), False (failure) or None (unknown).
    """

    episode_index: int
    progress: np.ndarray
    points: np.ndarray | None = None
    scale: int | None = None
    source: str = "rollout"
    outcome: bool | None = None

    def __post_init__(self) -> None:
        if self.source not in ("demo", "rollout"):
            raise CurveError(
                f"episode {self.episode_index}: source must be 'demo' or 'rollout', got {self.source!r}"
            )
        p = np.asarray(self.progress, dtype=np.float64)
        if p.ndim != 1 or p.size == 0:
            raise CurveError(
                f"episode {self.episode_index}: progress must be a non-empty 1-D array, got {p.shape}"
            )
        if not np.all(np.isfinite(p)):
            raise CurveError(f"episode {self.episode_index}: progress has NaN or infinite values")
        if p.min() < 0.0 or p.max() > 1.0:
            raise CurveError(
                f"episode {self.episode_index}: progress must lie in [0, 1], got range "
                f"[{p.min():.4g}, {p.max():.4g}] (scorers with points divide by their scale)"
            )
        object.__setattr__(self, "progress", p)
        if self.points is not None:
            q = np.asarray(self.points)
            if q.shape != p.shape:
                raise CurveError(
                    f"episode {self.episode_index}: points shape {q.shape} != progress {p.shape}"
                )
            if not np.issubdtype(q.dtype, np.integer):
                raise CurveError(
                    f"episode {self.episode_index}: points must be integers, got dtype {q.dtype}"
                )
            if self.scale is None or self.scale <= 0:
                raise CurveError(
                    f"episode {self.episode_index}: points need a positive scale, got {self.scale}"
                )
            if q.min() < 0 or q.max() > self.scale:
                raise CurveError(f"episode {self.episode_index}: points must lie in [0, {self.scale}]")
            object.__setattr__(self, "points", q.astype(np.int64))

    @property
    def last_frame(self) -> int:
        """T, the last original frame index."""
        return int(self.progress.size - 1)


def densify(frames: np.ndarray, values: np.ndarray, last_frame: int, *, integer: bool = False) -> np.ndarray:
    """Linearly interpolate native predictions onto every frame 0..last_frame.

    Args:
        frames: int array (N,) of native frame indices, strictly increasing, must include 0 and last_frame.
        values: array (N,) of progress (float) or points (int) at those frames.
        last_frame: T.
        integer: return int64, or None when linear interpolation between the native integer values does
            not land on integers at every frame (sparse native frames). Rounding would turn a slow rise
            into flat steps and change what the rules keep, so callers then compare in floats.

    Returns:
        array (T+1,), or None (see ``integer``).
    """
    f = np.asarray(frames, dtype=np.int64)
    v = np.asarray(values, dtype=np.float64)
    if f.ndim != 1 or f.shape != v.shape or f.size == 0:
        raise CurveError(f"native frames and values must be 1-D of equal length, got {f.shape} and {v.shape}")
    if np.any(np.diff(f) <= 0):
        raise CurveError("native frame indices must be strictly increasing (duplicates or unsorted rows)")
    if f[0] != 0 or f[-1] != last_frame:
        raise CurveError(
            f"native predictions must include frame 0 and the last frame {last_frame}, got {f[0]}..{f[-1]}"
        )
    if integer:
        if not np.all(np.mod(v, 1) == 0):
            raise CurveError("integer values (points) must be whole numbers")
        num, den = _interp_fraction(f, v.astype(np.int64), last_frame)
        if np.any(num % den):
            return None
        return num // den
    return np.interp(np.arange(last_frame + 1), f, v)


def _interp_fraction(f: np.ndarray, v: np.ndarray, last_frame: int) -> tuple[np.ndarray, np.ndarray]:
    """Exact linear interpolation as integer numerator / denominator per frame."""
    t = np.arange(last_frame + 1)
    seg = np.clip(np.searchsorted(f, t, side="right") - 1, 0, max(f.size - 2, 0))
    if f.size == 1:
        return v[np.zeros_like(t)], np.ones_like(t)
    a, b = f[seg], f[seg + 1]
    num = v[seg] * (b - t) + v[seg + 1] * (t - a)
    return num, b - a
