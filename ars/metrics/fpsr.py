"""FPSR(η) and EPCR(η): duration covered by intervals of rising progress (`eq:fpsr`, `app:fpsr`).

For one series with native prediction frames 0 = t_0 < ... < t_K = T and values p_{t_k}, the covered
fraction is

    C(η) = Σ_{k<K} (t_{k+1} − t_k) · 1[p_{t_{k+1}} − p_{t_k} > η] / T,

computed between adjacent native predictions, without interpolation. FPSR_i(η) = 1 − C(η) on a mismatch
series; EPCR_i(η) = C(η) on a correct series. Dataset scores are unweighted means over trajectories.

Integer outputs (points out of ``scale``) are compared in integers: Δ > η·scale, with η·scale taken
exactly from η's decimal value, so 1 point is never 1e-3 ± float error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from ars.metrics.series import MetricsInputError, Series

Eta = float | str | Fraction


def as_fraction(eta: Eta) -> Fraction:
    """η as an exact rational from its decimal spelling (1e-3 → 1/1000); must be finite and >= 0."""
    if isinstance(eta, float) and not math.isfinite(eta):
        raise MetricsInputError(f"tolerance eta must be finite, got {eta!r}")
    try:
        q = eta if isinstance(eta, Fraction) else Fraction(str(eta))
    except (ValueError, ZeroDivisionError):
        raise MetricsInputError(f"tolerance eta={eta!r} is not a number") from None
    if q < 0:
        raise MetricsInputError(f"tolerance eta must be >= 0, got {eta!r}")
    return q


def points_threshold(eta: Eta, scale: int) -> int:
    """The integer m with Δ > η·scale ⇔ Δ > m for integer Δ: m = floor(η·scale), exact.

    E.g. scale 1000: η = 1e-4 → 0 (one point counts), η = 1e-3 → 1 (one point does not).
    """
    return math.floor(as_fraction(eta) * int(scale))


def rising_intervals(series: Series, eta: Eta = 0) -> np.ndarray:
    """bool (K,): whether p_{t_{k+1}} − p_{t_k} > η for each pair of adjacent native predictions."""
    if series.points is not None:
        assert series.scale is not None
        return np.diff(series.points) > points_threshold(eta, series.scale)
    return np.diff(series.progress) > float(as_fraction(eta))


def covered_fraction(series: Series, eta: Eta = 0) -> float:
    """C(η) in [0, 1]: share of the duration T covered by intervals whose increase exceeds η."""
    widths = np.diff(series.frames)
    return float(widths[rising_intervals(series, eta)].sum() / series.terminal_frame)


def fpsr_one(series: Series, eta: Eta = 0) -> float:
    """FPSR_i(η) = 1 − C(η) of one mismatch series (`eq:fpsr`)."""
    return 1.0 - covered_fraction(series, eta)


def fpsr(mismatch: Sequence[Series], eta: Eta = 0) -> float:
    """Dataset FPSR(η): unweighted mean of FPSR_i(η) over mismatch series."""
    _nonempty(mismatch, "FPSR", "mismatch")
    return float(np.mean([fpsr_one(s, eta) for s in mismatch]))


def epcr(correct: Sequence[Series], eta: Eta = 0) -> float:
    """Dataset EPCR(η): unweighted mean of C(η) over correct (expert) series (`app:fpsr`)."""
    _nonempty(correct, "EPCR", "correct")
    return float(np.mean([covered_fraction(s, eta) for s in correct]))


def _nonempty(series: Sequence[Series], metric: str, group: str) -> None:
    if len(series) == 0:
        raise MetricsInputError(f"{metric} needs at least one {group} series, got none")
