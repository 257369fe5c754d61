"""Statistics of binary trial outcomes: Wilson score interval, Fisher's exact test, Holm adjustment.

Pure functions; rates are fractions 0..1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Z95 = 1.959963984540054  # standard normal quantile at 0.975


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float] | None:
    """Wilson score interval for a binomial proportion (default 95%); None when ``n == 0``."""
    if not 0 <= successes <= n:
        raise ValueError(f"successes={successes} must be within 0..n={n}")
    if n == 0:
        return None
    p = successes / n
    z2 = z * z
    denom = 1 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    # Clamp float error at the bounds (0/n must give exactly 0, n/n exactly 1).
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


def fisher_two_sided(s1: int, n1: int, s2: int, n2: int) -> float | None:
    """Two-sided Fisher exact test p-value for successes s1/n1 vs s2/n2; None if either n is 0."""
    if n1 == 0 or n2 == 0:
        return None
    from scipy.stats import fisher_exact

    return float(fisher_exact([[s1, n1 - s1], [s2, n2 - s2]], alternative="two-sided").pvalue)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values (same order as given), capped at 1."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: pvalues[i])
    adjusted = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted
