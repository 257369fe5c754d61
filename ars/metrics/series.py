"""One trajectory's native progress predictions under one instruction, and the pair of them.

A semantic-mismatch sample (`sec:semantic-mismatch`) is one expert video scored twice: under its correct
instruction and under a mismatch instruction naming the other object. Metrics use the native prediction
frames only (no interpolation), which must include frame 0 and the terminal frame T.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ars.common.errors import ArsError

# progress and points / scale must agree this closely (float32 storage of points / 1000 is ~6e-8 off).
CONSISTENCY_ATOL = 1e-6


class MetricsInputError(ArsError, ValueError):
    """Predictions the metrics cannot use; the message names the series or column and the fix."""


@dataclass(frozen=True)
class Series:
    """Native predictions of one (pair, instruction).

    Attributes:
        frames: int64 (K+1,), strictly increasing original frame indices; frames[0] == 0 and
            frames[-1] == T >= 1, the terminal frame.
        progress: float64 (K+1,), progress at those frames (0..1; [-1, 1] for SOLE-R1's signed convention).
        points: int64 (K+1,) native integer outputs (any sign), or None for float-valued predictors.
            When present, every metric of this series is computed from them: increments in integers,
            progress as points / scale.
        scale: what ``points`` are out of (1000 for ARS); None when ``points`` is None.
        name: how errors refer to this series, e.g. "pair 3 (mismatch)".
    """

    frames: np.ndarray
    progress: np.ndarray
    points: np.ndarray | None = None
    scale: int | None = None
    name: str = "series"

    def __post_init__(self) -> None:
        f = np.asarray(self.frames)
        if f.ndim != 1 or not np.issubdtype(f.dtype, np.integer):
            raise MetricsInputError(
                f"{self.name}: frames must be a 1-D integer array, got {f.dtype} {f.shape}"
            )
        f = f.astype(np.int64)
        if f.size < 2:
            raise MetricsInputError(
                f"{self.name}: needs native predictions at frame 0 and a terminal frame T >= 1, got "
                f"{f.size} frame(s)"
            )
        if np.any(np.diff(f) <= 0):
            raise MetricsInputError(f"{self.name}: frame indices must be strictly increasing (no duplicates)")
        if f[0] != 0:
            raise MetricsInputError(
                f"{self.name}: native predictions must include frame 0 (first is {f[0]}); score frame 0 too"
            )
        p = np.asarray(self.progress, dtype=np.float64)
        if p.shape != f.shape:
            raise MetricsInputError(f"{self.name}: progress shape {p.shape} != frames shape {f.shape}")
        if not np.all(np.isfinite(p)):
            raise MetricsInputError(f"{self.name}: progress has NaN or infinite values")
        object.__setattr__(self, "frames", f)
        object.__setattr__(self, "progress", p)
        if self.points is None:
            if self.scale is not None:
                raise MetricsInputError(f"{self.name}: scale given without points")
            return
        q = np.asarray(self.points)
        if q.shape != f.shape or not np.issubdtype(q.dtype, np.integer):
            raise MetricsInputError(
                f"{self.name}: points must be an integer array shaped like frames, got {q.dtype} {q.shape}"
            )
        if not isinstance(self.scale, int | np.integer) or isinstance(self.scale, bool) or self.scale <= 0:
            raise MetricsInputError(f"{self.name}: points need a positive integer scale, got {self.scale!r}")
        q = q.astype(np.int64)
        off = np.abs(q / int(self.scale) - p)
        if off.max() > CONSISTENCY_ATOL:
            k = int(off.argmax())
            raise MetricsInputError(
                f"{self.name}: progress {p[k]:.6g} at frame {f[k]} is not points / scale = {q[k]} / "
                f"{self.scale}; fix the scale (column 'scale' or metadata 'points_scale') or the points"
            )
        object.__setattr__(self, "points", q)
        object.__setattr__(self, "scale", int(self.scale))

    @property
    def terminal_frame(self) -> int:
        """T, the last frame of the episode (its native predictions include it)."""
        return int(self.frames[-1])

    @property
    def values(self) -> np.ndarray:
        """What increments and ranks are computed on: int64 points when present, else float progress."""
        return self.points if self.points is not None else self.progress

    @property
    def progress_values(self) -> np.ndarray:
        """Float progress (K+1,): points / scale when points are present (the native values), else
        progress."""
        if self.points is not None:
            assert self.scale is not None
            return self.points / self.scale
        return self.progress


@dataclass(frozen=True)
class Pair:
    """One video under both instructions; both series share the terminal frame T."""

    pair_id: object
    correct: Series
    mismatch: Series

    def __post_init__(self) -> None:
        if self.correct.terminal_frame != self.mismatch.terminal_frame:
            raise MetricsInputError(
                f"pair {self.pair_id}: correct predictions end at frame {self.correct.terminal_frame} but "
                f"mismatch ones at {self.mismatch.terminal_frame}; both score the same video, so each must "
                "include its terminal frame"
            )
