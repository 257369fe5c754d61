"""Paired statistics for comparing two policies evaluated on the same held-out initial states.

Inputs are episode outcomes (success = True / 1, failure = False / 0) of method A and of a baseline B,
laid out as ``(n_seeds, n_states)`` arrays: row ``i`` is training seed ``i``, column ``j`` is held-out
initial state ``j``, and the columns of A and B refer to the same states. Rates and differences are
fractions in 0..1 (not percent); p-values are two-sided and exact (integer binomial tails, p = 0.5).

- `mcnemar_exact`: pooled (seed, state) pairs, exact McNemar test on the discordant pairs.
- `sign_test`: per-state success averaged over seeds, exact sign test, ties dropped.
- `wilson_interval`: Wilson score interval for one binomial proportion.
- `bootstrap_diff_interval` / `bootstrap_mean_interval`: percentile intervals from a cluster bootstrap
  over states (a state's column moves with all its seeds; A and B share the resampled columns).
- `compare`: all of the above that a report needs, as a JSON-ready dict.

Pure: numpy and the standard library only. Bad input raises `StatsError` (a `ValueError`).
"""

from __future__ import annotations

import math
import operator
import statistics
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from fractions import Fraction

import numpy as np

from ars.common.errors import ArsError

TIE_TOLERANCE = 1e-12
# Rows of resampled state indices drawn per batch are capped so that one batch holds about this many.
_BOOTSTRAP_BATCH_CELLS = 2_000_000


class StatsError(ArsError, ValueError):
    """Input that these statistics cannot be computed from; the message names the problem."""


def _plain(value: object) -> object:
    """numpy scalars -> Python int / float / bool, so that `json.dumps` accepts the result."""
    if isinstance(value, np.generic):
        return value.item()
    return value


@dataclass(frozen=True)
class _Result:
    def to_dict(self) -> dict[str, int | float]:
        """The fields as plain Python ints and floats (JSON-ready)."""
        return {k: _plain(v) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class McNemar(_Result):
    """Exact McNemar test over ``n`` pooled pairs; ``p_value`` uses only the discordant pairs."""

    n: int
    a_only: int  # A success, B failure
    b_only: int  # B success, A failure
    both: int
    neither: int
    p_value: float


@dataclass(frozen=True)
class SignTest(_Result):
    """Exact sign test over ``n`` paired values; ties (|x - y| <= 1e-12) are dropped from ``p_value``."""

    n: int
    positive: int  # x > y
    negative: int  # x < y
    ties: int
    p_value: float


@dataclass(frozen=True)
class Interval(_Result):
    """Point ``estimate`` with a two-sided percentile interval [``low``, ``high``] at ``level``."""

    estimate: float
    low: float
    high: float
    level: float
    resamples: int


def as_dict(result: _Result) -> dict[str, int | float]:
    """Any result of this module as a JSON-ready dict (same as ``result.to_dict()``)."""
    return result.to_dict()


# --------------------------------------------------------------------------------------- validation


def _count(value: object, name: str) -> int:
    if isinstance(value, bool | np.bool_):
        raise StatsError(f"{name} must be an integer count, got a boolean {value!r}")
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise StatsError(f"{name} must be an integer count, got {value!r}") from None


def _level(level: float) -> float:
    try:
        level = float(level)
    except (TypeError, ValueError):
        raise StatsError(f"level must be a number between 0 and 1, got {level!r}") from None
    if not 0.0 < level < 1.0:  # also rejects NaN
        raise StatsError(f"level must lie strictly between 0 and 1, got {level!r}")
    return level


def _outcomes(values: object, name: str, ndim: int) -> np.ndarray:
    """Booleans or 0/1 numbers -> bool array of dimension ``ndim``; anything else is a StatsError."""
    arr = np.asarray(values)
    if arr.ndim != ndim:
        shape = "a 1-D sequence" if ndim == 1 else "a 2-D (n_seeds, n_states) array"
        raise StatsError(f"{name} must be {shape}, got shape {arr.shape}")
    if arr.size == 0:
        raise StatsError(f"{name} is empty: no outcomes to compare")
    if arr.dtype == np.bool_:
        return arr
    if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise StatsError(f"{name} has non-boolean outcomes (dtype {arr.dtype}); expected booleans or 0/1")
    if np.issubdtype(arr.dtype, np.floating) and np.isnan(arr).any():
        raise StatsError(f"{name} contains NaN outcomes")
    bad = ~((arr == 0) | (arr == 1))
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        value = arr[where].item()
        raise StatsError(f"{name} has non-boolean outcomes: {value!r} at index {where}; expected 0/1")
    return arr.astype(bool)


def _values(values: object, name: str) -> np.ndarray:
    """A 1-D sequence of finite floats."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise StatsError(f"{name} must be a sequence of numbers") from None
    if arr.ndim != 1:
        raise StatsError(f"{name} must be a 1-D sequence, got shape {arr.shape}")
    if arr.size == 0:
        raise StatsError(f"{name} is empty: no values to compare")
    if np.isnan(arr).any():
        raise StatsError(f"{name} contains NaN")
    if np.isinf(arr).any():
        raise StatsError(f"{name} contains an infinite value")
    return arr


def _same_length(a: np.ndarray, b: np.ndarray, names: str) -> None:
    if len(a) != len(b):
        raise StatsError(f"{names} differ in length: {len(a)} vs {len(b)}")


def _same_shape(a: np.ndarray, b: np.ndarray) -> None:
    if a.shape != b.shape:
        raise StatsError(f"a and b differ in shape: {a.shape} vs {b.shape}")


# --------------------------------------------------------------------------------------------- tests


def binom_two_sided(k: int, n: int) -> float:
    """Exact two-sided binomial p-value for ``k`` successes in ``n`` trials at p = 0.5.

    min(1, 2 * P(X <= min(k, n - k))), summed in exact integer arithmetic; n = 0 gives 1.0.
    """
    k, n = _count(k, "k"), _count(n, "n")
    if n < 0 or not 0 <= k <= n:
        raise StatsError(f"need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(k, n - k) + 1))
    return float(min(Fraction(1), Fraction(2 * tail, 2**n)))


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> McNemar:
    """Exact McNemar test on paired outcomes.

    a, b: equal-length 1-D sequences (length n) of booleans (or 0/1): outcomes of methods A and B on
    the same pooled (seed, state) pairs, in the same order.
    """
    xa, xb = _outcomes(a, "a", 1), _outcomes(b, "b", 1)
    _same_length(xa, xb, "a and b")
    a_only = int(np.count_nonzero(xa & ~xb))
    b_only = int(np.count_nonzero(~xa & xb))
    return McNemar(
        n=len(xa),
        a_only=a_only,
        b_only=b_only,
        both=int(np.count_nonzero(xa & xb)),
        neither=int(np.count_nonzero(~xa & ~xb)),
        p_value=binom_two_sided(min(a_only, b_only), a_only + b_only),
    )


def sign_test(x: Sequence[float], y: Sequence[float]) -> SignTest:
    """Exact sign test on paired values.

    x, y: equal-length 1-D sequences (length n) of finite floats, e.g. per-state success of A and B
    averaged over seeds. A pair with |x - y| <= 1e-12 is a tie and does not enter the p-value.
    """
    vx, vy = _values(x, "x"), _values(y, "y")
    _same_length(vx, vy, "x and y")
    d = vx - vy
    tie = np.abs(d) <= TIE_TOLERANCE
    positive = int(np.count_nonzero(~tie & (d > 0)))
    negative = int(np.count_nonzero(~tie & (d < 0)))
    return SignTest(
        n=len(d),
        positive=positive,
        negative=negative,
        ties=int(np.count_nonzero(tie)),
        p_value=binom_two_sided(min(positive, negative), positive + negative),
    )


def wilson_interval(successes: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Wilson score interval (low, high) for ``successes`` out of ``n`` at confidence ``level``.

    n = 0 gives (0.0, 1.0). The bounds are fractions in 0..1; low is exactly 0 at 0 successes and
    high exactly 1 at n successes.
    """
    k, n = _count(successes, "successes"), _count(n, "n")
    level = _level(level)
    if n < 0 or not 0 <= k <= n:
        raise StatsError(f"need 0 <= successes <= n, got successes={k}, n={n}")
    if n == 0:
        return (0.0, 1.0)
    z = statistics.NormalDist().inv_cdf(0.5 + level / 2.0)
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z / (1.0 + z2n) * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n))
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return (low, high)


# ----------------------------------------------------------------------------------------- bootstrap


def _bootstrap(a: np.ndarray, b: np.ndarray | None, level: float, resamples: int, seed: int) -> Interval:
    """Percentile interval of mean(a) [- mean(b)] under resampling of the state columns."""
    level = _level(level)
    resamples = _count(resamples, "resamples")
    if resamples < 1:
        raise StatsError(f"resamples must be at least 1, got {resamples}")
    # Every column holds n_seeds outcomes, so the mean of a resampled array is the mean of its
    # resampled per-state column means.
    per_state = a.mean(axis=0)
    estimate = float(a.mean())
    if b is not None:
        per_state = per_state - b.mean(axis=0)
        estimate -= float(b.mean())
    n_states = per_state.shape[0]
    rng = np.random.default_rng(seed)
    batch = max(1, _BOOTSTRAP_BATCH_CELLS // n_states)
    stats = np.empty(resamples)
    for start in range(0, resamples, batch):
        rows = min(batch, resamples - start)
        idx = rng.integers(0, n_states, size=(rows, n_states))
        stats[start : start + rows] = per_state[idx].mean(axis=1)
    alpha = 1.0 - level
    low, high = np.quantile(stats, [alpha / 2.0, 1.0 - alpha / 2.0])
    return Interval(estimate=estimate, low=float(low), high=float(high), level=level, resamples=resamples)


def bootstrap_diff_interval(
    a: np.ndarray, b: np.ndarray, level: float = 0.95, resamples: int = 10000, seed: int = 0
) -> Interval:
    """Cluster-bootstrap percentile interval for mean(a) - mean(b).

    a, b: (n_seeds, n_states) boolean or 0/1 outcome arrays of methods A and B, of the same shape, with
    columns aligned by state. Each resample draws n_states columns with replacement and applies the
    same columns to a and b. Deterministic for a given ``seed`` (numpy ``default_rng``).
    """
    xa, xb = _outcomes(a, "a", 2), _outcomes(b, "b", 2)
    _same_shape(xa, xb)
    return _bootstrap(xa, xb, level, resamples, seed)


def bootstrap_mean_interval(
    a: np.ndarray, level: float = 0.95, resamples: int = 10000, seed: int = 0
) -> Interval:
    """Cluster-bootstrap percentile interval for mean(a), one method's success rate.

    a: (n_seeds, n_states) boolean or 0/1 outcome array; resampling as in `bootstrap_diff_interval`.
    """
    return _bootstrap(_outcomes(a, "a", 2), None, level, resamples, seed)


# ------------------------------------------------------------------------------------------- report


def compare(
    a: np.ndarray, b: np.ndarray, level: float = 0.95, resamples: int = 10000, seed: int = 0
) -> dict[str, dict[str, int | float]]:
    """Method A against baseline B on the same states, as a JSON-ready dict.

    a, b: (n_seeds, n_states) boolean or 0/1 outcome arrays of the same shape, columns aligned by state.
    Returns {"mcnemar": ..., "sign_test": ..., "diff": ...}: McNemar over the n_seeds * n_states pooled
    pairs, the sign test over the per-state means over seeds, and `bootstrap_diff_interval`.
    """
    xa, xb = _outcomes(a, "a", 2), _outcomes(b, "b", 2)
    _same_shape(xa, xb)
    return {
        "mcnemar": mcnemar_exact(xa.ravel(), xb.ravel()).to_dict(),
        "sign_test": sign_test(xa.mean(axis=0), xb.mean(axis=0)).to_dict(),
        "diff": bootstrap_diff_interval(xa, xb, level=level, resamples=resamples, seed=seed).to_dict(),
    }
