"""FPSR(η) / EPCR(η) on hand-computed native curves (`eq:fpsr`, `app:fpsr`, `tab:fpsr-sensitivity`)."""

import numpy as np
import pytest

from ars.metrics import (
    ETAS,
    MetricsInputError,
    Series,
    covered_fraction,
    epcr,
    fpsr,
    fpsr_one,
    tolerance_table,
)
from ars.metrics.fpsr import points_threshold
from ars.metrics.tolerance import eta_key


def S(frames, progress, points=None, scale=None):
    return Series(
        np.array(frames), np.array(progress, dtype=float), None if points is None else np.array(points), scale
    )


def test_duration_weighted_fraction_of_rising_intervals():
    # widths 2, 3, 5 (T = 10); increments +0.2 (rises), 0 (flat), +0.3 (rises) -> covered (2 + 5) / 10 = 0.7
    s = S([0, 2, 5, 10], [0.0, 0.2, 0.2, 0.5])
    assert covered_fraction(s) == pytest.approx(0.7)
    assert fpsr_one(s) == pytest.approx(0.3)
    assert epcr([s]) == pytest.approx(0.7)


def test_falls_do_not_count_and_weights_are_durations_not_counts():
    # 0.5 -> 0.3 falls over [0, 4], 0.3 -> 0.6 rises over [4, 8]: covered 4 / 8
    assert fpsr_one(S([0, 4, 8], [0.5, 0.3, 0.6])) == pytest.approx(0.5)
    # one rising interval of width 1 out of T = 10: FPSR 0.9 (counting intervals would give 0.5)
    assert fpsr_one(S([0, 1, 10], [0.0, 1.0, 1.0])) == pytest.approx(0.9)


def test_dataset_score_is_the_unweighted_mean_over_trajectories():
    a = S([0, 2, 5, 10], [0.0, 0.2, 0.2, 0.5])  # FPSR 0.3 over T = 10
    b = S([0, 2], [0.5, 0.5])  # flat: FPSR 1 over T = 2
    # mean (0.3 + 1) / 2 = 0.65; pooling durations would give 1 - 7 / 12 = 0.4167
    assert fpsr([a, b]) == pytest.approx(0.65)
    assert epcr([a, b]) == pytest.approx(0.35)


def test_flat_predictor_has_fpsr_one_and_epcr_zero_at_every_tolerance():
    flat = [S([0, 3, 6], [0.2, 0.2, 0.2]), S([0, 1], [0.0, 0.0])]
    for eta in ETAS:
        assert fpsr(flat, eta) == 1.0
        assert epcr(flat, eta) == 0.0


def test_tolerance_table_in_floats():
    # increments 0.004, 0.0005, 0.0155 over widths 1, 1, 1 (T = 3); counted when > eta:
    # eta 0 -> 3/3, 1e-4 -> 3/3, 1e-3 -> 2/3 (0.0005 drops), 0.005 -> 1/3, 0.01 -> 1/3
    s = S([0, 1, 2, 3], [0.0, 0.004, 0.0045, 0.02])
    table = tolerance_table([s], [s])
    assert list(table) == ["0", "0.0001", "0.001", "0.005", "0.01"]
    expected = [1, 1, 2 / 3, 1 / 3, 1 / 3]
    for (eta, row), cover in zip(table.items(), expected, strict=True):
        assert row["epcr"] == pytest.approx(cover), eta
        assert row["fpsr"] == pytest.approx(1 - cover), eta


def test_only_increments_strictly_above_eta_count():
    # points 0 -> 5 -> 11 out of 1000: eta 0.005 is 5 points; +5 is not above it, +6 is
    s = S([0, 1, 2], [0.0, 0.005, 0.011], [0, 5, 11], 1000)
    assert covered_fraction(s, 0.005) == pytest.approx(0.5)
    assert covered_fraction(s, "0.005") == pytest.approx(0.5)


def test_integer_points_are_compared_in_integers_not_float_progress():
    # 0.010 - 0.009 is 0.0010000000000000009 in floats, so a float comparison counts it at eta = 1e-3 ...
    assert 0.010 - 0.009 > 0.001
    floats = S([0, 1], [0.009, 0.010])
    assert covered_fraction(floats, 0.001) == 1.0
    # ... but it is exactly 1 point, and 1 > 1e-3 * 1000 = 1 is false
    points = S([0, 1], [0.009, 0.010], [9, 10], 1000)
    assert covered_fraction(points, 0.001) == 0.0
    assert covered_fraction(points, 1e-4) == 1.0  # 1 > 0.1
    assert covered_fraction(points, 0) == 1.0


def test_signed_and_affine_sole_r1_thresholds_in_raw_units():
    # raw steps +1, +1, +2. Signed p = raw / 100 (scale 100), affine (raw + 100) / 200 (scale 200).
    signed = S([0, 1, 2, 3], [0.0, 0.01, 0.02, 0.04], [0, 1, 2, 4], 100)
    affine = S([0, 1, 2, 3], [0.5, 0.505, 0.51, 0.52], [100, 101, 102, 104], 200)
    # signed: eta 0.005 -> 0.5 raw, all steps count; eta 0.01 -> 1 raw, only the +2 step counts
    assert covered_fraction(signed, 0.005) == 1.0
    assert covered_fraction(signed, 0.01) == pytest.approx(1 / 3)
    # affine: eta 0.005 -> 1 raw unit (same as signed at 0.01), eta 0.01 -> 2 raw units, nothing counts
    assert covered_fraction(affine, 0.005) == pytest.approx(1 / 3)
    assert covered_fraction(affine, 0.01) == 0.0


def test_points_threshold_is_exact():
    assert [points_threshold(e, 1000) for e in ETAS] == [0, 0, 1, 5, 10]
    assert [points_threshold(e, 1000) for e in (0.0, 1e-4, 1e-3, 0.005, 0.01)] == [0, 0, 1, 5, 10]
    assert points_threshold(0.01, 100) == 1 and points_threshold(0.005, 200) == 1


def test_eta_keys_and_bad_tolerances():
    assert [eta_key(e) for e in (0, 0.0, 1e-4, 1e-3, 0.005, 0.01)] == ["0", "0", *ETAS[1:]]
    with pytest.raises(MetricsInputError, match=">= 0"):
        fpsr([S([0, 1], [0, 1])], -0.1)
    with pytest.raises(MetricsInputError, match="finite"):
        fpsr([S([0, 1], [0, 1])], float("nan"))
    with pytest.raises(MetricsInputError, match="at least one mismatch"):
        fpsr([])
