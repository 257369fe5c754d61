"""The figures of a model on held-out episodes, against the teacher at its native frames. Pure (numpy).

Per episode: Pearson correlation of the model's progress with the teacher's (undefined, and left out of
the median, when either curve is flat), absolute errors, and whether the teacher's value lies in the
model's 80 % interval ``mean +- 1.28 * sigma`` (sigma: the ensemble's spread, read as a normal's std).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

Z80 = 1.2815515655446004  # two-sided 80 % interval of a normal: mean +- Z80 * sigma


def correlation(a: np.ndarray, b: np.ndarray) -> float | None:
    """Pearson correlation of two curves of equal length; None when either is constant."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if a.size < 2 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def held_out_figures(
    predictions: Mapping[int, tuple[np.ndarray, np.ndarray]],
    targets: Mapping[int, np.ndarray],
    native: Mapping[int, np.ndarray],
) -> dict:
    """Figures over held-out episodes.

    Args:
        predictions: episode -> (progress (T+1,), uncertainty (T+1,)) of the model at every frame.
        targets: episode -> teacher progress (T+1,) at every frame.
        native: episode -> the teacher's native frames (the figures read these frames only).

    Returns:
        ``mse`` (pooled over native frames), ``mae``, ``correlation_median``, ``correlation`` per episode,
        ``coverage_80`` (share of native frames inside the 80 % interval), ``frames``.
    """
    errors, covered, per_episode = [], [], {}
    for ep in sorted(predictions):
        p, s = (np.asarray(x, np.float64) for x in predictions[ep])
        idx = np.asarray(native[ep], np.int64)
        t = np.asarray(targets[ep], np.float64)[idx]
        e = p[idx] - t
        errors.append(e)
        covered.append(np.abs(e) <= Z80 * s[idx])
        per_episode[int(ep)] = correlation(p[idx], t)
    err = np.concatenate(errors) if errors else np.zeros(0)
    cov = np.concatenate(covered) if covered else np.zeros(0, bool)
    valid = [c for c in per_episode.values() if c is not None]
    return {
        "mse": float(np.mean(err**2)) if err.size else None,
        "mae": float(np.mean(np.abs(err))) if err.size else None,
        "correlation_median": float(np.median(valid)) if valid else None,
        "correlation": per_episode,
        "episodes_without_correlation": sorted(e for e, c in per_episode.items() if c is None),
        "coverage_80": float(cov.mean()) if cov.size else None,
        "frames": int(err.size),
    }


def uncertainty_scale(
    predictions: Mapping[int, tuple[np.ndarray, np.ndarray]],
    targets: Mapping[int, np.ndarray],
    native: Mapping[int, np.ndarray],
    coverage: float = 0.8,
) -> float:
    """The factor c that puts the teacher inside ``mean +- Z80 * c * sigma`` at ``coverage`` of the native
    frames of these episodes: the ``coverage`` quantile of |error| / (Z80 sigma) over frames with sigma > 0
    (1.0 when there are none). A calibration of the ensemble's spread, fitted on held-out episodes."""
    ratios = []
    for ep in sorted(predictions):
        p, s = (np.asarray(x, np.float64) for x in predictions[ep])
        idx = np.asarray(native[ep], np.int64)
        err = np.abs(p[idx] - np.asarray(targets[ep], np.float64)[idx])
        sig = s[idx]
        ratios.append(err[sig > 0] / (Z80 * sig[sig > 0]))
    r = np.concatenate(ratios) if ratios else np.zeros(0)
    return float(np.quantile(r, coverage)) if r.size and np.quantile(r, coverage) > 0 else 1.0
