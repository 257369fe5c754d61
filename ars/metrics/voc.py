"""Value-Order Correlation (`sec:semantic-mismatch`, after GVL).

VOC is the mean over correct-instruction series of the Spearman rank correlation between the native
progress predictions and their frame indices. Ties get average ranks (Spearman = Pearson correlation of
the ranks). A constant curve has no defined correlation and counts as 0.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ars.metrics.series import MetricsInputError, Series


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman rank correlation of two 1-D arrays of equal length; NaN when either is constant."""
    x, y = np.asarray(x), np.asarray(y)
    if x.shape != y.shape or x.ndim != 1:
        raise MetricsInputError(f"spearman needs two 1-D arrays of equal length, got {x.shape}, {y.shape}")
    rx = pd.Series(x).rank(method="average").to_numpy(dtype=np.float64)
    ry = pd.Series(y).rank(method="average").to_numpy(dtype=np.float64)
    rx, ry = rx - rx.mean(), ry - ry.mean()
    den = np.sqrt((rx * rx).sum() * (ry * ry).sum())
    if den == 0:
        return float("nan")
    return float((rx * ry).sum() / den)


def voc_one(series: Series) -> float:
    """Spearman(progress, frame index) of one series in [-1, 1]; 0 for a constant curve."""
    rho = spearman(series.values, series.frames)
    return 0.0 if np.isnan(rho) else rho


def voc(correct: Sequence[Series]) -> float:
    """Dataset VOC: unweighted mean of :func:`voc_one` over correct-instruction series."""
    if len(correct) == 0:
        raise MetricsInputError("VOC needs at least one correct series, got none")
    return float(np.mean([voc_one(s) for s in correct]))
