"""Progress-curve diagnostics on dense per-frame curves (`app:progress-diagnostics`).

* Zero increments: among the candidate chunks of horizon H (starts t with t + H <= T, as the curation
  rules use by default), the share with Δ_t = p_{t+H} − p_t == 0, pooled over all episodes.
* Local progress under outcome conditioning: over adjacent-frame intervals (p_t, p_{t+1}), the share of
  non-increasing ones (Δ <= 0) on success-predicted trajectories and of increasing ones (Δ > 0) on
  failure-predicted trajectories, each micro-averaged over its group's intervals. The paper restricts
  this to trajectories whose conditioned and unconditioned runs predict the same outcome
  (:func:`agreeing_outcomes`).

Curves are dense arrays over frames 0..T: int arrays (points) are compared exactly in integers, float
arrays in floats (a linearly interpolated flat segment is exactly flat).
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from ars.metrics.series import MetricsInputError


@dataclass(frozen=True)
class Share:
    """count of matching items out of total; fraction = count / total (NaN when total is 0)."""

    count: int
    total: int

    @property
    def fraction(self) -> float:
        return self.count / self.total if self.total else float("nan")


@dataclass(frozen=True)
class OutcomeShares:
    """success_non_increasing: Δ <= 0 intervals on success-predicted trajectories;
    failure_increasing: Δ > 0 intervals on failure-predicted trajectories."""

    success_non_increasing: Share
    failure_increasing: Share


def _curve(curve: object, key: object) -> np.ndarray:
    c = np.asarray(curve)
    if c.ndim != 1 or c.size == 0:
        raise MetricsInputError(f"episode {key}: a dense curve must be a non-empty 1-D array, got {c.shape}")
    if np.issubdtype(c.dtype, np.integer):
        return c.astype(np.int64)
    c = c.astype(np.float64)
    if not np.all(np.isfinite(c)):
        raise MetricsInputError(f"episode {key}: dense curve has NaN or infinite values")
    return c


def _items(curves: Mapping[Hashable, object] | Iterable[object]) -> Iterable[tuple[object, object]]:
    return curves.items() if isinstance(curves, Mapping) else enumerate(curves)


def chunk_deltas(curve: np.ndarray, horizon: int) -> np.ndarray:
    """Δ_t = p_{t+H} − p_t for t = 0..T−H, shape (max(T−H+1, 0),); same dtype family as ``curve``."""
    if not isinstance(horizon, int | np.integer) or isinstance(horizon, bool) or horizon < 1:
        raise MetricsInputError(f"horizon H must be an integer >= 1, got {horizon!r}")
    c = _curve(curve, "?")
    return c[horizon:] - c[: max(c.size - horizon, 0)]


def zero_increment_share(curves: Mapping[Hashable, object] | Iterable[object], horizon: int) -> Share:
    """Chunks with Δ_t == 0 out of all candidate chunks (t + H <= T) of all episodes, pooled.

    Args:
        curves: dense per-frame progress (T+1,) per episode, as a list or {episode: curve}.
        horizon: H in frames. Episodes with T < H have no candidate chunks.
    """
    zero = total = 0
    for key, raw in _items(curves):
        d = chunk_deltas(_curve(raw, key), horizon)
        zero += int((d == 0).sum())
        total += int(d.size)
    return Share(zero, total)


def outcome_interval_shares(
    curves: Mapping[Hashable, object], predicted_success: Mapping[Hashable, bool]
) -> OutcomeShares:
    """Adjacent-frame interval shares by predicted outcome, micro-averaged within each group.

    Args:
        curves: {episode: dense per-frame progress (T+1,)}.
        predicted_success: {episode: True if the run predicts success, False for failure}; every episode
            of ``curves`` needs one (filter first, e.g. with :func:`agreeing_outcomes`).
    """
    missing = [k for k in curves if k not in predicted_success]
    if missing:
        raise MetricsInputError(
            f"no predicted outcome for {len(missing)} episode(s), e.g. {missing[:5]}; give one per curve"
        )
    non_inc = n_success = inc = n_failure = 0
    for key, raw in curves.items():
        d = np.diff(_curve(raw, key))
        if bool(predicted_success[key]):
            non_inc += int((d <= 0).sum())
            n_success += int(d.size)
        else:
            inc += int((d > 0).sum())
            n_failure += int(d.size)
    return OutcomeShares(Share(non_inc, n_success), Share(inc, n_failure))


def agreeing_outcomes(
    conditioned: Mapping[Hashable, bool], unconditioned: Mapping[Hashable, bool]
) -> list[Hashable]:
    """Episodes present in both runs whose predicted outcomes agree, in ``conditioned``'s order."""
    return [k for k, v in conditioned.items() if k in unconditioned and bool(unconditioned[k]) == bool(v)]
