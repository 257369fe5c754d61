"""Output conventions that turn each predictor's raw outputs into evaluated progress
(`app:output-normalization`).

Each convention returns :class:`Normalized`: float progress, plus the native integers and their scale
when the raw outputs are whole numbers, so tolerances are compared in integers (`app:fpsr`). Write
``points`` and ``scale`` alongside ``progress`` in the predictions file to get that behaviour.

=================  ==========================================  =====================
name               progress                                   points / scale
=================  ==========================================  =====================
lrm, robometer     raw (already 0..1)                          none
r2vlm              raw / 100, raw in [0, 100]                  raw / 100 when whole
sole_r1            raw / 100 in [-1, 1] (main convention)      raw / 100 when whole
sole_r1_affine     (raw + 100) / 200 in [0, 1] (diagnostic)    (raw + 100) / 200
topreward_linear   (max(raw, -30) + 30) / 30, raw a log-prob   none
topreward_prob     exp(raw), the token probability             none
ars                points / 1000, points integers 0..1000      points / 1000
=================  ==========================================  =====================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ars.metrics.series import MetricsInputError

TOPREWARD_FLOOR = -30.0  # the fixed lower bound of TOPReward's linear normalisation
ARS_SCALE = 1000


@dataclass(frozen=True)
class Normalized:
    """progress: float64 (N,); points: int64 (N,) or None; scale: int or None; clipped: how many raw
    outputs a lower bound clipped (TOPReward linear only; the paper reports none)."""

    progress: np.ndarray
    points: np.ndarray | None = None
    scale: int | None = None
    clipped: int = 0


def _raw(raw: object, name: str, lo: float, hi: float) -> np.ndarray:
    r = np.asarray(raw, dtype=np.float64)
    if r.ndim != 1:
        raise MetricsInputError(f"{name}: raw outputs must be a 1-D array, got shape {r.shape}")
    if np.any(np.isnan(r)) or np.any(r < lo) or np.any(r > hi):
        bad = r[np.isnan(r) | (r < lo) | (r > hi)][0]
        raise MetricsInputError(f"{name}: raw output {bad!r} is outside [{lo:g}, {hi:g}]")
    return r


def _whole(r: np.ndarray) -> np.ndarray | None:
    return r.astype(np.int64) if np.all(np.isfinite(r)) and np.all(np.mod(r, 1) == 0) else None


def identity(raw: object) -> Normalized:
    """LRM and Robometer: raw progress in [0, 1], no rescaling."""
    return Normalized(_raw(raw, "lrm/robometer", 0.0, 1.0))


def r2vlm(raw: object) -> Normalized:
    """R²VLM: raw in [0, 100] → raw / 100."""
    r = _raw(raw, "r2vlm", 0.0, 100.0)
    pts = _whole(r)
    return Normalized(r / 100.0, pts, 100 if pts is not None else None)


def sole_r1(raw: object) -> Normalized:
    """SOLE-R1 main convention: signed raw in [-100, 100] → raw / 100 in [-1, 1] (initial zero kept)."""
    r = _raw(raw, "sole_r1", -100.0, 100.0)
    pts = _whole(r)
    return Normalized(r / 100.0, pts, 100 if pts is not None else None)


def sole_r1_affine(raw: object) -> Normalized:
    """SOLE-R1 affine diagnostic: (raw + 100) / 200 = (p + 1) / 2 in [0, 1]; halves CMPG."""
    r = _raw(raw, "sole_r1_affine", -100.0, 100.0)
    pts = _whole(r + 100.0)
    return Normalized((r + 100.0) / 200.0, pts, 200 if pts is not None else None)


def topreward_linear(raw: object) -> Normalized:
    """TOPReward primary convention: log-prob raw <= 0 → (max(raw, -30) + 30) / 30 in [0, 1]."""
    r = _raw(raw, "topreward_linear", -np.inf, 0.0)
    return Normalized(
        (np.maximum(r, TOPREWARD_FLOOR) - TOPREWARD_FLOOR) / -TOPREWARD_FLOOR,
        clipped=int((r < TOPREWARD_FLOOR).sum()),
    )


def topreward_prob(raw: object) -> Normalized:
    """TOPReward probability diagnostic: exp(raw), the probability of the True token, in [0, 1]."""
    return Normalized(np.exp(_raw(raw, "topreward_prob", -np.inf, 0.0)))


def ars(points: object) -> Normalized:
    """ARS: integer points 0..1000 → points / 1000, points kept for integer comparisons."""
    r = _raw(points, "ars", 0.0, float(ARS_SCALE))
    pts = _whole(r)
    if pts is None:
        raise MetricsInputError("ars: points must be whole numbers 0..1000")
    return Normalized(pts / ARS_SCALE, pts, ARS_SCALE)


def topreward_minmax_visual(raw: object) -> np.ndarray:
    """Within-trajectory min–max rescaling of TOPReward log-probs, for plots only (never for metrics)."""
    r = _raw(raw, "topreward_minmax_visual", -np.inf, 0.0)
    lo, hi = r.min(), r.max()
    if not np.isfinite(lo) or hi == lo:
        raise MetricsInputError("topreward_minmax_visual: needs finite raw outputs that are not all equal")
    return (r - lo) / (hi - lo)


CONVENTIONS: dict[str, Callable[[object], Normalized]] = {
    "lrm": identity,
    "robometer": identity,
    "r2vlm": r2vlm,
    "sole_r1": sole_r1,
    "sole_r1_affine": sole_r1_affine,
    "topreward_linear": topreward_linear,
    "topreward_prob": topreward_prob,
    "ars": ars,
}


def normalize(convention: str, raw: object) -> Normalized:
    """Apply the named convention to one trajectory's raw outputs (N,)."""
    if convention not in CONVENTIONS:
        raise MetricsInputError(f"unknown output convention {convention!r}; known: {', '.join(CONVENTIONS)}")
    return CONVENTIONS[convention](raw)
