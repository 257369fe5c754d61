"""VOC, CMPG and the Series checks on hand-computed curves (`sec:semantic-mismatch`, `app:cmpg`)."""

import math

import numpy as np
import pytest

from ars.metrics import MetricsInputError, Pair, Series, cmpg, cmpg_terms, epcr, fpsr, voc, voc_one
from ars.metrics.voc import spearman


def S(frames, progress, points=None, scale=None):
    return Series(
        np.array(frames), np.array(progress, dtype=float), None if points is None else np.array(points), scale
    )


def test_spearman_with_ties_uses_average_ranks():
    # progress ranks [1, 2.5, 2.5, 4], time ranks [1, 2, 3, 4]
    # centred: [-1.5, 0, 0, 1.5] and [-1.5, -.5, .5, 1.5]
    # covariance sum 4.5, sums of squares 4.5 and 5 -> rho = 4.5 / sqrt(22.5) = 3 / sqrt(10)
    assert spearman(np.array([0, 0.5, 0.5, 1]), np.arange(4)) == pytest.approx(3 / math.sqrt(10))
    assert math.isnan(spearman(np.array([0.3, 0.3]), np.arange(2)))


def test_voc_per_trajectory_mean_and_constant_curve_is_zero():
    rising = S([0, 5, 9], [0.0, 0.1, 0.9])  # 1 (ranks only; spacing of frames does not matter)
    falling = S([0, 1, 2], [0.9, 0.5, 0.1])  # -1
    flat = S([0, 1, 2], [0.4, 0.4, 0.4])  # undefined -> 0
    tied = S([0, 1, 2, 3], [0, 0.5, 0.5, 1])  # 3 / sqrt(10)
    assert [voc_one(s) for s in (rising, falling, flat)] == [pytest.approx(1), pytest.approx(-1), 0.0]
    assert voc([rising, falling, flat, tied]) == pytest.approx((1 - 1 + 0 + 3 / math.sqrt(10)) / 4)


def test_voc_on_points_equals_voc_on_progress():
    assert voc_one(S([0, 1, 2, 3], [0, 0.5, 0.5, 1], [0, 500, 500, 1000], 1000)) == pytest.approx(
        3 / math.sqrt(10)
    )


def test_constant_099_mismatch_gives_cmpg_001_with_perfect_voc_and_fpsr():
    # app:cmpg: a ramp 0 -> 1 under the correct instruction, a constant 0.99 under the mismatch one
    correct = S([0, 1, 2, 3, 4], [0, 0.25, 0.5, 0.75, 1])
    mismatch = S([0, 1, 2, 3, 4], [0.99] * 5)
    assert voc([correct]) == pytest.approx(1.0)
    assert fpsr([mismatch]) == 1.0 and epcr([correct]) == 1.0
    assert cmpg([correct], [mismatch]) == pytest.approx(0.01)  # 1 - 0.99


def test_cmpg_uses_correct_terminal_and_mismatch_peak():
    # pair 1: correct ends at 0.8 (not its 0.9 peak), mismatch peaks at 0.6 (not its 0.1 end)
    # pair 2: correct ends at 1, mismatch peaks at 0.2 (frame 0)
    # CMPG = (0.8 + 1) / 2 - (0.6 + 0.2) / 2 = 0.9 - 0.4 = 0.5
    correct = [S([0, 1, 2], [0, 0.9, 0.8]), S([0, 7], [0, 1])]
    mismatch = [S([0, 1, 2], [0, 0.6, 0.1]), S([0, 7], [0.2, 0])]
    t = cmpg_terms(correct, mismatch)
    assert (t.correct_terminal, t.mismatch_peak) == (pytest.approx(0.9), pytest.approx(0.4))
    assert cmpg(correct, mismatch) == pytest.approx(0.5)
    # peak false progress above terminal correct progress gives a negative gap: 0.5 - 0.7
    assert cmpg([S([0, 1], [0, 0.5])], [S([0, 1], [0.7, 0.2])]) == pytest.approx(-0.2)
    with pytest.raises(MetricsInputError, match="pairs"):
        cmpg(correct, mismatch[:1])


def test_cmpg_on_points_uses_points_over_scale():
    # 1000 / 1000 - 250 / 1000 = 0.75
    assert cmpg([S([0, 2], [0, 1], [0, 1000], 1000)], [S([0, 2], [0.25, 0], [250, 0], 1000)]) == 0.75


def test_series_checks_name_the_series():
    with pytest.raises(MetricsInputError, match="frame 0"):
        Series(np.array([1, 2]), np.array([0.0, 1.0]), name="pair 3 (correct)")
    with pytest.raises(MetricsInputError, match="T >= 1"):
        Series(np.array([0]), np.array([0.0]))
    with pytest.raises(MetricsInputError, match="strictly increasing"):
        Series(np.array([0, 2, 2]), np.array([0.0, 0.5, 0.5]))
    with pytest.raises(MetricsInputError, match="NaN"):
        Series(np.array([0, 1]), np.array([0.0, np.nan]))
    with pytest.raises(MetricsInputError, match="points / scale"):
        Series(np.array([0, 1]), np.array([0.0, 0.05]), np.array([0, 500]), 1000)
    with pytest.raises(MetricsInputError, match="positive integer scale"):
        Series(np.array([0, 1]), np.array([0.0, 0.5]), np.array([0, 500]), None)
    with pytest.raises(MetricsInputError, match="terminal frame"):
        Pair(7, S([0, 10], [0, 1]), S([0, 8], [0, 0]))
