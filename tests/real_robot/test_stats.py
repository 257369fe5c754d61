"""Wilson intervals, Fisher exact tests and Holm adjustment against known values."""

from __future__ import annotations

import math

import pytest
from scipy.stats import binomtest

from real_robot.stats import fisher_two_sided, holm, wilson


def test_wilson_closed_forms_at_the_bounds():
    z2 = 1.959963984540054**2
    assert wilson(0, 10) == (0.0, pytest.approx(z2 / (10 + z2)))  # 0.2775
    assert wilson(10, 10) == (pytest.approx(10 / (10 + z2)), 1.0)  # 0.7225
    assert wilson(0, 10)[1] == pytest.approx(0.27753, abs=1e-5)


@pytest.mark.parametrize("k, n", [(163, 200), (168, 200), (116, 200), (1, 7), (50, 100), (3, 4)])
def test_wilson_matches_scipy(k, n):
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    low, high = wilson(k, n)
    assert low == pytest.approx(ci.low, abs=1e-9) and high == pytest.approx(ci.high, abs=1e-9)


def test_wilson_known_value_for_the_paper_rate():
    low, high = wilson(163, 200)  # 81.5 %
    assert (round(low, 4), round(high, 4)) == (0.7554, 0.8627)
    assert low < 163 / 200 < high


def test_wilson_of_no_trials_is_none_and_bad_counts_raise():
    assert wilson(0, 0) is None
    with pytest.raises(ValueError):
        wilson(5, 4)


def test_fisher_reproduces_the_paper_outcome_conditioning_test():
    # app:realrobot-outcome: 81.5 % vs 84.0 % over 200 trials each, two-sided p = 0.597
    p = fisher_two_sided(163, 200, 168, 200)
    assert round(p, 3) == 0.597
    assert fisher_two_sided(168, 200, 163, 200) == pytest.approx(p)


def test_fisher_known_small_table():
    # Fisher's tea-tasting table [[3, 1], [1, 3]]: two-sided p = 34/70
    assert fisher_two_sided(3, 4, 1, 4) == pytest.approx(34 / 70)
    assert fisher_two_sided(5, 5, 5, 5) == pytest.approx(1.0)
    assert fisher_two_sided(1, 0 + 1, 0, 0) is None


def test_fisher_separates_demo_only_from_ars_ref():
    # tab:realrobot: 58.0 % vs 81.5 % over 200 trials each is far beyond chance
    assert fisher_two_sided(116, 200, 163, 200) < 1e-6


def test_holm_adjustment():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])
    assert holm([]) == []
    assert all(not math.isnan(x) for x in holm([0.2]))
