"""Progress-curve diagnostics on dense curves (`app:progress-diagnostics`)."""

import math

import numpy as np
import pytest

from ars.metrics import MetricsInputError
from ars.metrics.diagnostics import Share, agreeing_outcomes, outcome_interval_shares, zero_increment_share


def test_zero_increment_share_pools_candidate_chunks():
    curves = {
        # T = 5, H = 2: starts 0..3, deltas p2-p0 = 0, p3-p1 = .5, p4-p2 = .5, p5-p3 = .5 -> 1 zero of 4
        "a": np.array([0, 0, 0, 0.5, 0.5, 1]),
        # integer points, T = 2: one start, 100 - 100 = 0 -> 1 of 1
        "b": np.array([100, 100, 100]),
        # T = 1 < H: no candidate chunk
        "c": np.array([0.0, 1.0]),
    }
    share = zero_increment_share(curves, horizon=2)
    assert (share.count, share.total) == (2, 5) and share.fraction == pytest.approx(0.4)
    assert zero_increment_share(list(curves.values()), 2) == share


def test_interpolated_flat_native_segment_is_exactly_flat():
    # native 0.3 at frames 0 and 10, 0.7 at 20: every chunk of H = 5 inside [0, 10] has delta exactly 0
    dense = np.interp(np.arange(21), [0, 10, 20], [0.3, 0.3, 0.7])
    share = zero_increment_share([dense], horizon=5)  # starts 0..15; zero for t = 0..5
    assert (share.count, share.total) == (6, 16)


def test_bad_horizon_and_curve():
    with pytest.raises(MetricsInputError, match="horizon"):
        zero_increment_share([np.zeros(3)], 0)
    with pytest.raises(MetricsInputError, match="episode 0"):
        zero_increment_share([np.array([0.0, np.nan])], 1)


def test_outcome_interval_shares_are_micro_averaged_per_group():
    curves = {
        "a": np.array([0, 0.2, 0.2, 0.1, 0.5]),  # success: diffs .2, 0, -.1, .4 -> 2 non-increasing of 4
        "b": np.array([0.0, 1.0]),  # success: 0 of 1
        "c": np.array([0, 0.1, 0.1, 0]),  # failure: diffs .1, 0, -.1 -> 1 increasing of 3
        "d": np.array([0, 10, 20]),  # failure, points: 2 increasing of 2
    }
    s = outcome_interval_shares(curves, {"a": True, "b": True, "c": False, "d": False})
    # micro: 2/5 = 0.4 (a macro mean would be 0.25); 3/5 = 0.6
    assert s.success_non_increasing == Share(2, 5) and s.success_non_increasing.fraction == pytest.approx(0.4)
    assert s.failure_increasing == Share(3, 5) and s.failure_increasing.fraction == pytest.approx(0.6)
    with pytest.raises(MetricsInputError, match="no predicted outcome for 1"):
        outcome_interval_shares(curves, {"a": True, "b": True, "c": False})


def test_agreeing_outcomes_and_empty_share():
    assert agreeing_outcomes({"a": True, "b": False, "c": True}, {"a": True, "b": True, "d": False}) == ["a"]
    assert math.isnan(Share(0, 0).fraction)
