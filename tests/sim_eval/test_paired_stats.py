"""Paired statistics (sim_eval.paired_stats) against hand-computed values."""

import json

import numpy as np
import pytest

from sim_eval.paired_stats import (
    Interval,
    McNemar,
    SignTest,
    StatsError,
    as_dict,
    binom_two_sided,
    bootstrap_diff_interval,
    bootstrap_mean_interval,
    compare,
    mcnemar_exact,
    sign_test,
    wilson_interval,
)

R = 2000  # bootstrap resamples in these tests


@pytest.mark.parametrize(
    ("k", "n", "expected"),
    [
        (0, 5, 2 * 1 / 32),  # 2 * C(5,0) / 2^5 = 0.0625
        (5, 5, 2 * 1 / 32),  # symmetric: min(5, 0) = 0
        (1, 10, 2 * 11 / 1024),  # 2 * (C(10,0) + C(10,1)) / 2^10 = 22/1024
        (9, 10, 2 * 11 / 1024),
        (2, 6, 2 * 22 / 64),  # 2 * (1 + 6 + 15) / 64 = 0.6875
        (5, 10, 1.0),  # 2 * (1+10+45+120+210+252)/1024 = 1276/1024 -> capped at 1
        (3, 6, 1.0),  # 2 * (1+6+15+20)/64 = 84/64 -> capped
        (0, 0, 1.0),
    ],
)
def test_binom_two_sided(k, n, expected):
    assert binom_two_sided(k, n) == pytest.approx(expected, rel=1e-15)


def test_binom_two_sided_large_n_is_exact_and_tiny():
    # 2 * C(2000, 0) / 2^2000 ~ 1.7e-602 underflows to 0.0 as a float, without an overflow error
    assert binom_two_sided(0, 2000) == 0.0
    # 400 of 1000 is 6.3 standard deviations (sqrt(250) = 15.8) below 500: normal tail 2 * 1.3e-10
    assert 1e-10 < binom_two_sided(400, 1000) < 1e-9


def test_mcnemar_all_discordant_favour_a():
    # 6 A-only, 3 both, 2 neither: p = 2 * C(6,0) / 2^6 = 2/64 = 0.03125
    a = [True] * 6 + [True] * 3 + [False] * 2
    b = [False] * 6 + [True] * 3 + [False] * 2
    r = mcnemar_exact(a, b)
    assert r == McNemar(n=11, a_only=6, b_only=0, both=3, neither=2, p_value=0.03125)


def test_mcnemar_mixed_discordant_and_zero_discordant():
    # 4 A-only, 1 B-only: p = 2 * (C(5,0) + C(5,1)) / 2^5 = 12/32 = 0.375; accepts 0/1 numbers too
    a = [1, 1, 1, 1, 0, 1, 0]
    b = [0, 0, 0, 0, 1, 1, 0]
    r = mcnemar_exact(a, b)
    assert (r.n, r.a_only, r.b_only, r.both, r.neither) == (7, 4, 1, 1, 1)
    assert r.p_value == pytest.approx(0.375)
    # no discordant pair -> binom_two_sided(0, 0) = 1
    assert mcnemar_exact([True, False], [True, False]).p_value == 1.0


def test_sign_test_nine_to_one():
    # 9 positive, 1 negative: p = 2 * (1 + 10) / 1024
    x = [0.6] * 9 + [0.2]
    y = [0.4] * 9 + [0.6]
    r = sign_test(x, y)
    assert r == SignTest(n=10, positive=9, negative=1, ties=0, p_value=pytest.approx(22 / 1024))


def test_sign_test_drops_ties_including_float_noise():
    # 0.1 + 0.2 - 0.3 = 5.6e-17 <= 1e-12 counts as a tie; 5 positive, 0 negative, 3 ties:
    # p = 2 * C(5,0) / 2^5 = 0.0625
    x = [0.1 + 0.2, 1 / 3, 0.5] + [1.0] * 5
    y = [0.3, 1 / 3, 0.5] + [0.0] * 5
    r = sign_test(x, y)
    assert (r.n, r.positive, r.negative, r.ties) == (8, 5, 0, 3)
    assert r.p_value == pytest.approx(0.0625)
    assert sign_test([0.5], [0.5]).p_value == 1.0  # all ties


def test_wilson_interval_known_values():
    # z = 1.959964, z^2/n = 0.384146; centre = (0.8 + 0.192073) / 1.384146 = 0.716738;
    # half = z / 1.384146 * sqrt(0.16/10 + 3.841459/400) = 1.415996 * 0.160011 = 0.226575
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)
    # 0 of 10: low exactly 0; high = 0.192073/1.384146 + 1.415996 * sqrt(3.841459/400) = 0.2775
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-4)
    assert wilson_interval(10, 10)[1] == 1.0
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_wilson_interval_symmetry_and_level():
    low, high = wilson_interval(3, 10)
    mirror_low, mirror_high = wilson_interval(7, 10)
    assert low == pytest.approx(1 - mirror_high) and high == pytest.approx(1 - mirror_low)
    # a higher level widens the interval
    lo99, hi99 = wilson_interval(3, 10, level=0.99)
    assert lo99 < low and hi99 > high


def test_bootstrap_identical_arrays_give_zero():
    rng = np.random.default_rng(1)
    a = rng.random((3, 20)) < 0.5
    r = bootstrap_diff_interval(a, a.copy(), resamples=R)
    assert r == Interval(estimate=0.0, low=0.0, high=0.0, level=0.95, resamples=R)


def test_bootstrap_all_ones_against_all_zeros():
    a, b = np.ones((3, 10), dtype=bool), np.zeros((3, 10), dtype=bool)
    r = bootstrap_diff_interval(a, b, resamples=R)
    assert (r.estimate, r.low, r.high) == (1.0, 1.0, 1.0)
    m = bootstrap_mean_interval(a, resamples=R)
    assert (m.estimate, m.low, m.high) == (1.0, 1.0, 1.0)


def test_bootstrap_two_states_hand_computed():
    # per-state differences (averaged over 2 seeds) are 0 and 1; a resample of 2 states has mean
    # 0, 0.5 or 1 with probabilities 1/4, 1/2, 1/4, so the 2.5% / 97.5% quantiles are 0 and 1
    a = np.array([[0, 1], [0, 1]])
    b = np.array([[0, 0], [0, 0]])
    r = bootstrap_diff_interval(a, b, resamples=R)
    assert (r.estimate, r.low, r.high) == (0.5, 0.0, 1.0)


def test_bootstrap_resamples_whole_state_columns():
    # a column's seeds move together and a and b share the resampled columns: with b = a except in
    # one state's column, every resample differs by a multiple of 1/n_states, never a fraction of it
    a = np.zeros((4, 5), dtype=bool)
    b = a.copy()
    a[:, 2] = True  # state 2: A succeeds on all 4 seeds, B on none
    r = bootstrap_diff_interval(a, b, level=0.5, resamples=R)
    assert r.estimate == pytest.approx(0.2)
    for bound in (r.low, r.high):
        assert bound * 5 == pytest.approx(round(bound * 5))


def test_bootstrap_deterministic_and_contains_estimate():
    rng = np.random.default_rng(7)
    a = rng.random((3, 40)) < 0.7
    b = rng.random((3, 40)) < 0.4
    r1 = bootstrap_diff_interval(a, b, resamples=R, seed=3)
    r2 = bootstrap_diff_interval(a, b, resamples=R, seed=3)
    assert r1 == r2
    assert r1 != bootstrap_diff_interval(a, b, resamples=R, seed=4)
    assert r1.estimate == pytest.approx(a.mean() - b.mean())
    assert r1.low < r1.estimate < r1.high
    m = bootstrap_mean_interval(a, resamples=R, seed=3)
    assert m.estimate == pytest.approx(a.mean()) and m.low < m.estimate < m.high
    narrow = bootstrap_diff_interval(a, b, level=0.5, resamples=R, seed=3)
    assert r1.low < narrow.low and narrow.high < r1.high


def test_compare_is_json_ready_and_consistent():
    rng = np.random.default_rng(11)
    a = (rng.random((3, 15)) < 0.6).astype(int)
    b = rng.random((3, 15)) < 0.5
    out = compare(a, b, resamples=R)
    assert set(out) == {"mcnemar", "sign_test", "diff"}
    assert json.loads(json.dumps(out)) == out
    assert out["mcnemar"] == mcnemar_exact(a.ravel(), b.ravel()).to_dict()
    assert out["mcnemar"]["n"] == 45
    assert out["sign_test"] == as_dict(sign_test(a.mean(axis=0), b.mean(axis=0)))
    assert out["sign_test"]["n"] == 15
    assert out["diff"] == bootstrap_diff_interval(a, b, resamples=R).to_dict()
    for section in out.values():
        assert all(type(v) in (int, float) for v in section.values())


@pytest.mark.parametrize(
    ("call", "problem"),
    [
        (lambda: mcnemar_exact([True, False], [True]), "differ in length"),
        (lambda: mcnemar_exact([], []), "empty"),
        (lambda: mcnemar_exact([True, 0.5], [True, False]), "non-boolean"),
        (lambda: mcnemar_exact([1, 2], [1, 0]), "non-boolean"),
        (lambda: mcnemar_exact(["yes", "no"], [True, False]), "non-boolean"),
        (lambda: mcnemar_exact([1.0, float("nan")], [1, 0]), "NaN"),
        (lambda: sign_test([0.1, 0.2], [0.3]), "differ in length"),
        (lambda: sign_test([], []), "empty"),
        (lambda: sign_test([0.1, float("nan")], [0.1, 0.2]), "NaN"),
        (lambda: bootstrap_diff_interval(np.ones((2, 3)), np.ones((2, 4))), "differ in shape"),
        (lambda: bootstrap_diff_interval(np.ones((2, 0)), np.ones((2, 0))), "empty"),
        (lambda: bootstrap_diff_interval(np.ones(3), np.ones(3)), "2-D"),
        (lambda: bootstrap_mean_interval(np.array([[1.0, np.nan]])), "NaN"),
        (lambda: bootstrap_mean_interval(np.ones((2, 2)), resamples=0), "resamples"),
        (lambda: bootstrap_mean_interval(np.ones((2, 2)), level=1.0), "level"),
        (lambda: compare(np.ones((2, 3)), np.ones((3, 2))), "differ in shape"),
        (lambda: binom_two_sided(6, 5), "0 <= k <= n"),
        (lambda: binom_two_sided(1.5, 5), "integer"),
        (lambda: wilson_interval(-1, 5), "0 <= successes <= n"),
        (lambda: wilson_interval(1, 5, level=0.0), "level"),
    ],
)
def test_bad_input_names_the_problem(call, problem):
    with pytest.raises(StatsError, match=problem):
        call()
    assert issubclass(StatsError, ValueError)
