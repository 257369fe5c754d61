"""Output conventions of `app:output-normalization` and what they do to the metrics (`app:cmpg`)."""

import math

import numpy as np
import pytest

from ars.metrics import MetricsInputError, Series, cmpg, epcr, fpsr, voc
from ars.metrics import normalization as nz


def series(frames, n: nz.Normalized) -> Series:
    return Series(np.array(frames), n.progress, n.points, n.scale)


def test_r2vlm_divides_by_100_and_keeps_whole_outputs_as_points():
    n = nz.normalize("r2vlm", [0, 45, 100])
    assert n.progress.tolist() == [0, 0.45, 1] and n.points.tolist() == [0, 45, 100] and n.scale == 100
    assert nz.r2vlm([0.5, 10]).points is None
    with pytest.raises(MetricsInputError, match="outside"):
        nz.r2vlm([0, 101])


def test_sole_r1_signed_and_affine():
    assert nz.sole_r1([-100, 0, 50]).progress.tolist() == [-1, 0, 0.5]
    a = nz.sole_r1_affine([-100, 0, 50])
    assert a.progress.tolist() == [0, 0.5, 0.75] and a.points.tolist() == [0, 100, 150] and a.scale == 200


def test_sole_r1_affine_halves_cmpg_and_keeps_voc_and_zero_tolerance_scores():
    # correct raw 0, 40, 60; mismatch raw 0, 20, -10.
    # signed: terminal 0.6, peak 0.2 -> CMPG 0.4. affine: terminal 160/200 = 0.8, peak 120/200 = 0.6 -> 0.2
    f = [0, 1, 2]
    out = {}
    for conv in ("sole_r1", "sole_r1_affine"):
        c, m = series(f, nz.normalize(conv, [0, 40, 60])), series(f, nz.normalize(conv, [0, 20, -10]))
        out[conv] = (cmpg([c], [m]), voc([c]), fpsr([m]), epcr([c]))
    assert out["sole_r1"][0] == pytest.approx(0.4) and out["sole_r1_affine"][0] == pytest.approx(0.2)
    assert out["sole_r1"][1:] == out["sole_r1_affine"][1:] == (1.0, 0.5, 1.0)


def test_topreward_linear_and_probability():
    assert nz.topreward_linear([-30, -15, 0]).progress.tolist() == [0, 0.5, 1]
    clipped = nz.topreward_linear([-45, -3])
    assert clipped.progress == pytest.approx([0, 0.9]) and clipped.clipped == 1
    assert nz.topreward_prob([0, math.log(0.5)]).progress == pytest.approx([1, 0.5])
    with pytest.raises(MetricsInputError, match="outside"):
        nz.topreward_prob([0.1])


def test_probability_keeps_voc_and_zero_tolerance_but_compresses_small_increments():
    f = [0, 1, 2]
    c_raw, m_raw = [-12, -6, -0.5], [-20, -10, -11]
    lin = [series(f, nz.topreward_linear(r)) for r in (c_raw, m_raw)]
    prob = [series(f, nz.topreward_prob(r)) for r in (c_raw, m_raw)]
    for c, m in (lin, prob):
        # mismatch rises then falls: covered 1/2 at eta 0; correct rises throughout
        assert (voc([c]), fpsr([m]), epcr([c])) == (pytest.approx(1), 0.5, 1.0)
    # linear CMPG: 29.5/30 - 20/30 = 0.31667; probability: e^-0.5 - e^-10 = 0.60649
    assert cmpg(*[[s] for s in lin]) == pytest.approx(9.5 / 30)
    assert cmpg(*[[s] for s in prob]) == pytest.approx(math.exp(-0.5) - math.exp(-10))
    # the mismatch rise is 10/30 in linear units but e^-10 - e^-20 = 4.5e-5 < 1e-4 as a probability
    assert fpsr([lin[1]], 1e-4) == 0.5 and fpsr([prob[1]], 1e-4) == 1.0


def test_ars_points_and_identity_and_registry():
    n = nz.normalize("ars", [0, 500, 1000])
    assert n.progress.tolist() == [0, 0.5, 1] and n.points.dtype == np.int64 and n.scale == 1000
    with pytest.raises(MetricsInputError, match="whole"):
        nz.ars([0, 0.5])
    with pytest.raises(MetricsInputError, match="outside"):
        nz.ars([0, 1001])
    assert nz.normalize("robometer", [0, 0.3]).points is None
    with pytest.raises(MetricsInputError, match="known: lrm, robometer"):
        nz.normalize("gvl", [0])


def test_minmax_is_for_plots_only_and_rescales_within_the_trajectory():
    assert nz.topreward_minmax_visual([-10, -5, 0]).tolist() == [0, 0.5, 1]
