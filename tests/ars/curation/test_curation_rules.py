"""Selection rules on hand-made curves: candidates, zero, stage bins, ties, integer points, edge episodes."""

import numpy as np
import pytest

from ars.curation.candidates import candidates
from ars.curation.rule_config import RuleConfig, RuleError
from ars.curation.rules import select
from ars.curation.stage_bins import bin_index, keep_count
from ars.data.curve import Curve, CurveError


def curve(ep, values, source="rollout", outcome=None, points=False):
    v = np.asarray(values)
    if points:
        return Curve(ep, v / 1000.0, v.astype(np.int64), 1000, source, outcome)
    return Curve(ep, v.astype(float), source=source, outcome=outcome)


def kept_frames(sel, ep):
    t = sel.table
    return t[(t.episode_index == ep) & t.kept].frame_index.tolist()


def test_candidates_stop_at_last_frame_minus_horizon():
    c = curve(0, [0.0, 0.1, 0.2, 0.2, 0.5, 0.4])  # T = 5
    cand = candidates(c, horizon=2)
    assert cand.frames.tolist() == [0, 1, 2, 3]
    assert np.allclose(cand.delta, [0.2, 0.1, 0.3, 0.2])


def test_include_tail_uses_last_frame_past_the_end():
    c = curve(0, [0.0, 0.1, 0.2, 0.2, 0.5, 0.4])
    cand = candidates(c, horizon=2, include_tail=True)
    assert cand.frames.tolist() == [0, 1, 2, 3, 4]
    assert cand.delta[-1] == pytest.approx(0.4 - 0.5)


def test_single_frame_and_short_episodes_have_no_candidates():
    assert candidates(curve(0, [0.5]), 1).frames.size == 0
    assert candidates(curve(0, [0.0, 0.2, 0.4]), 3).frames.size == 0
    assert candidates(curve(0, [0.0, 0.2, 0.4]), 3, include_tail=True).frames.tolist() == [0, 1]
    assert candidates(curve(0, [0.5]), 1, include_tail=True).frames.size == 0


def test_no_candidates_gives_null_ratio_and_warning():
    sel = select([curve(0, [0.5]), curve(1, [0.0, 1.0])], RuleConfig("zero", horizon=3))
    assert sel.summary["retained_ratio"] is None
    assert sel.summary["warnings"] and "no rollout candidates" in sel.summary["warnings"][0]
    assert len(sel.table) == 0


def test_zero_rule_keeps_strict_increases_only():
    sel = select([curve(0, [0.0, 0.2, 0.2, 0.2, 0.1, 0.3])], RuleConfig("zero", horizon=1))
    # deltas: +0.2, 0, 0, -0.1, +0.2
    assert kept_frames(sel, 0) == [0, 4]
    assert sel.summary["retained_ratio"] == pytest.approx(2 / 5)
    assert sel.summary["zero_delta_fraction"] == pytest.approx(2 / 5)


def test_flat_curve_keeps_nothing_under_zero_and_all_under_none():
    flat = [curve(0, [0.4] * 6)]
    assert select(flat, RuleConfig("zero", horizon=2)).summary["retained_ratio"] == 0.0
    assert select(flat, RuleConfig("none", horizon=2)).summary["retained_ratio"] == 1.0


def test_zero_rule_in_integer_points():
    # 0.3 - 0.299 in floats is 0.0010000000000000009; in points it is exactly 1.
    c = curve(0, [299, 300, 300], points=True)
    sel = select([c], RuleConfig("zero", horizon=1))
    assert kept_frames(sel, 0) == [0]
    assert sel.summary["units"] == "points/1000"
    assert sel.table.delta.tolist() == [0.001, 0.0]  # written as Δ_points / scale


def test_micro_average_over_episodes():
    a = curve(0, [0.0, 0.1, 0.2, 0.3])  # 3 candidates at H=1, all kept
    b = curve(1, [0.5] * 8)  # 7 candidates, none kept
    sel = select([a, b], RuleConfig("zero", horizon=1))
    assert sel.summary["retained_ratio"] == pytest.approx(3 / 10)  # not (1 + 0) / 2


def test_bins_half_open_with_one_in_last_bin():
    p = np.array([0.0, 0.124, 0.125, 0.5, 0.999, 1.0])
    assert bin_index(p, 8).tolist() == [0, 0, 1, 4, 7, 7]
    pts = np.array([0, 124, 125, 500, 999, 1000])
    assert bin_index(None, 8, pts, 1000).tolist() == [0, 0, 1, 4, 7, 7]


def test_bins_in_points_avoid_float_error():
    # 0.57 * 100 is 56.99999999999999 in floats; 570 points is exactly bin 57.
    assert bin_index(np.array([0.57]), 100).tolist() == [56]
    assert bin_index(None, 100, np.array([570]), 1000).tolist() == [57]


def test_keep_count_rounds_half_up_on_exact_alpha():
    assert keep_count(0.3, 10) == 3
    assert keep_count(0.5, 5) == 3
    assert keep_count(0.3, 5) == 2  # 1.5 -> 2
    assert keep_count(0.3, 1) == 0
    assert keep_count(1.0, 7) == 7


def test_stage_rule_ranks_within_bins_across_episodes():
    # B=2: frames with p < 0.5 go to bin 0, the rest to bin 1. H=1.
    a = curve(0, [0.0, 0.1, 0.4, 0.6, 0.9, 1.0])  # deltas .1 .3 .2 .3 .1 ; p_t bins 0 0 0 1 1
    b = curve(1, [0.2, 0.25, 0.7, 0.7])  # deltas .05 .45 0 ; bins 0 0 1
    sel = select([a, b], RuleConfig("stage", horizon=1, bins=2, alpha=0.5))
    # bin 0: (0,0,.1) (0,1,.3) (0,2,.2) (1,0,.05) (1,1,.45) -> n=5, keep 3: (1,1) (0,1) (0,2)
    # bin 1: (0,3,.3) (0,4,.1) (1,2,0) -> n=3, keep round(1.5)=2: (0,3) (0,4)
    assert kept_frames(sel, 0) == [1, 2, 3, 4]
    assert kept_frames(sel, 1) == [1]
    bins = sel.summary["per_bin"]
    assert [b["candidates"] for b in bins] == [5, 3]
    assert [b["kept"] for b in bins] == [3, 2]
    assert bins[0]["threshold"] == pytest.approx(0.2)
    assert bins[1]["threshold"] == pytest.approx(0.1)


def test_stage_ties_broken_by_episode_then_frame():
    a = curve(1, [0.0, 0.25, 0.5, 0.75])  # all deltas exactly 0.25 at H=1, bin 0 of B=1
    b = curve(0, [0.0, 0.25, 0.5])
    sel = select([a, b], RuleConfig("stage", horizon=1, bins=1, alpha=0.4))
    # n=5, keep 2: earliest (episode, frame) pairs among the equal deltas: (0,0) (0,1)
    assert kept_frames(sel, 0) == [0, 1]
    assert kept_frames(sel, 1) == []
    assert sel.summary["per_bin"][0]["tied_dropped"] == 3


def test_stage_keeps_nonpositive_unless_required():
    c = curve(0, [0.5, 0.5, 0.5, 0.4, 0.4])  # deltas 0, 0, -0.1, 0
    loose = select([c], RuleConfig("stage", horizon=1, bins=1, alpha=0.5))
    assert kept_frames(loose, 0) == [0, 1]
    strict = select([c], RuleConfig("stage", horizon=1, bins=1, alpha=0.5, require_positive=True))
    assert kept_frames(strict, 0) == []
    assert strict.summary["per_bin"][0]["threshold"] is None


def test_stage_threshold_is_integer_in_points():
    c = curve(0, [0, 10, 30, 31, 40], points=True)  # deltas 10 20 1 9
    sel = select([c], RuleConfig("stage", horizon=1, bins=1, alpha=0.5))
    assert kept_frames(sel, 0) == [0, 1]
    assert sel.summary["per_bin"][0]["threshold"] == 10
    assert isinstance(sel.summary["per_bin"][0]["threshold"], int)


def test_success_only_keeps_whole_successful_rollouts():
    s = curve(0, [0.0, 0.5, 0.2, 0.1], outcome=True)
    f = curve(1, [0.0, 0.5, 0.9, 0.95], outcome=False)
    sel = select([s, f], RuleConfig("success_only", horizon=1))
    assert kept_frames(sel, 0) == [0, 1, 2]
    assert kept_frames(sel, 1) == []


def test_success_only_without_labels_names_the_episodes():
    with pytest.raises(RuleError, match=r"episodes without one: \[3\]"):
        select([curve(3, [0.0, 1.0])], RuleConfig("success_only", horizon=1))


def test_demos_are_always_kept_and_unscored_demos_have_nan_progress():
    r = curve(0, [0.3, 0.3, 0.3])
    d = curve(1, [0.5, 0.2, 0.1], source="demo")
    sel = select([r, d], RuleConfig("zero", horizon=1), demo_episodes=[(2, 3)])
    t = sel.table
    assert t[t.source == "demo"].kept.all()
    assert kept_frames(sel, 1) == [0, 1]
    unscored = t[t.episode_index == 2]
    assert unscored.frame_index.tolist() == [0, 1, 2] and unscored.progress.isna().all()
    assert sel.summary["retained_ratio"] == 0.0  # only rollouts count
    assert sel.summary["demo_chunks"] == 5


def test_failed_episodes_are_counted():
    sel = select([curve(0, [0.0, 1.0])], RuleConfig("zero", horizon=1), failed_episodes=[7, 5])
    assert sel.summary["failed_episodes"] == [5, 7] and sel.summary["n_failed_episodes"] == 2


def test_table_schema():
    sel = select([curve(0, [0.0, 0.5, 1.0])], RuleConfig("zero", horizon=1))
    assert list(sel.table.columns) == ["episode_index", "frame_index", "progress", "delta", "kept", "source"]
    assert str(sel.table.kept.dtype) == "bool"


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(name="topk"), "known rules: none, success_only, zero, stage"),
        (dict(horizon=0), "horizon"),
        (dict(bins=0), "bins"),
        (dict(alpha=0.0), "alpha"),
        (dict(alpha=1.5), "alpha"),
    ],
)
def test_bad_rule_settings_name_the_key(kwargs, match):
    with pytest.raises(RuleError, match=match):
        RuleConfig(**kwargs)


def test_mixed_point_scales_are_refused():
    a = Curve(0, np.array([0.0, 1.0]), np.array([0, 1000]), 1000)
    b = Curve(1, np.array([0.0, 1.0]), np.array([0, 100]), 100)
    with pytest.raises(RuleError, match="mix point scales"):
        select([a, b], RuleConfig("zero", horizon=1))


@pytest.mark.parametrize(
    "values, match",
    [([0.0, 1.2], r"\[0, 1\]"), ([0.0, float("nan")], "NaN"), ([], "non-empty")],
)
def test_bad_curves_name_the_episode(values, match):
    with pytest.raises(CurveError, match=match):
        Curve(4, np.array(values, dtype=float))


# random_keep: a seeded uniform subset of the rollout candidates, by default as large as the zero rule's.


def ten_candidates(ep=0):
    """11 frames at H=1: 10 candidates, deltas + 0 0 - + 0 + 0 0 + (the zero rule keeps 4)."""
    return curve(ep, [0.0, 0.1, 0.1, 0.1, 0.05, 0.2, 0.2, 0.3, 0.3, 0.3, 0.4])


def kept_pairs(sel):
    t = sel.table
    t = t[(t.source == "rollout") & t.kept]
    return sorted(zip(t.episode_index.tolist(), t.frame_index.tolist(), strict=True))


@pytest.mark.parametrize("points", [False, True])
def test_random_keep_zero_ratio_keeps_as_many_as_the_zero_rule(points):
    def thousandths(ep, v):
        return curve(ep, v, points=True) if points else curve(ep, np.asarray(v) / 1000)

    curves = [
        thousandths(0, [0, 100, 100, 100, 50, 200, 200, 300]),  # H=2 deltas: + 0 - + + + (4 of 6)
        thousandths(1, [500, 500, 500, 500, 600]),  # 0 0 + (1 of 3)
    ]
    zero = select(curves, RuleConfig("zero", horizon=2))
    rand = select(curves, RuleConfig("random_keep", horizon=2, random_seed=3))
    assert zero.summary["rollout_kept"] == 5 and zero.summary["rollout_candidates"] == 9
    assert rand.summary["rollout_kept"] == 5 and rand.summary["rollout_candidates"] == 9
    assert rand.summary["retained_ratio"] == zero.summary["retained_ratio"] == pytest.approx(5 / 9)
    assert rand.summary["random_ratio_source"] == "zero"
    assert rand.summary["random_ratio"] == pytest.approx(5 / 9)
    assert rand.summary["random_seed"] == 3
    assert rand.summary["units"] == ("points/1000" if points else "float")


def test_random_keep_zero_ratio_counts_increases_in_points():
    # Float interpolation noise on a flat stretch: in floats Δ > 0 at both starts, in points Δ = 0.
    c = Curve(0, np.array([0.3, 0.3 + 1e-12, 0.3 + 2e-12]), np.array([300, 300, 300]), 1000)
    sel = select([c], RuleConfig("random_keep", horizon=1))
    assert (
        sel.summary["rollout_kept"] == select([c], RuleConfig("zero", horizon=1)).summary["rollout_kept"] == 0
    )
    assert sel.summary["random_ratio"] == 0.0


def test_random_keep_fixed_ratio_keeps_exactly_round_ratio_n():
    half = select([ten_candidates()], RuleConfig("random_keep", horizon=1, random_ratio=0.5))
    assert half.summary["rollout_kept"] == 5 and half.summary["retained_ratio"] == 0.5
    assert (half.summary["random_ratio_source"], half.summary["random_ratio"]) == ("fixed", 0.5)
    every = select([ten_candidates()], RuleConfig("random_keep", horizon=1, random_ratio=1))
    assert every.summary["rollout_kept"] == 10 and every.summary["random_ratio"] == 1.0
    # round half up, as the stage rule's keep_count: 0.25 * 10 = 2.5 -> 3
    assert (
        select([ten_candidates()], RuleConfig("random_keep", 1, random_ratio=0.25)).summary["rollout_kept"]
        == 3
    )


def test_random_keep_is_a_pure_function_of_seed_and_candidates():
    a, b = ten_candidates(0), ten_candidates(1)

    def kept(seed, curves):
        return kept_pairs(select(curves, RuleConfig("random_keep", 1, random_ratio=0.5, random_seed=seed)))

    assert kept(4, [a, b]) == kept(4, [a, b]) == kept(4, [b, a])  # candidates ordered by (episode, frame)
    assert len(kept(4, [a, b])) == 10
    assert len({tuple(kept(s, [a, b])) for s in range(5)}) > 1  # the seed changes the subset
    # One permutation per seed: a larger ratio keeps a superset.
    small = set(kept_pairs(select([a, b], RuleConfig("random_keep", 1, random_ratio=0.2, random_seed=4))))
    assert len(small) == 4 and small <= set(kept(4, [a, b]))


def test_random_keep_is_not_the_zero_selection():
    # Same count as the zero rule, but not chosen by Δ: with these seeds some kept chunk has Δ <= 0.
    c = ten_candidates()
    sels = [select([c], RuleConfig("random_keep", 1, random_seed=s)) for s in range(5)]
    assert all(s.summary["rollout_kept"] == 4 for s in sels)
    assert any((s.table[s.table.kept].delta <= 0).any() for s in sels)


def test_random_keep_keeps_demos_and_leaves_failed_rollouts_out():
    d = curve(1, [0.5, 0.2, 0.1], source="demo")
    sel = select(
        [ten_candidates(0), d],
        RuleConfig("random_keep", horizon=1, random_ratio=0.1),
        demo_episodes=[(2, 3)],
        failed_episodes=[5],
    )
    t = sel.table
    assert t[t.source == "demo"].kept.all() and len(t[t.source == "demo"]) == 5
    assert sel.summary["rollout_kept"] == 1 and sel.summary["failed_episodes"] == [5]
    assert 5 not in set(t.episode_index)
    with pytest.raises(RuleError, match="needs progress"):
        select([], RuleConfig("random_keep", horizon=1), unscored_rollouts=[(0, 5, True)])


def test_random_keep_table_has_progress_and_delta():
    sel = select([ten_candidates()], RuleConfig("random_keep", horizon=1))
    zero = select([ten_candidates()], RuleConfig("zero", horizon=1))
    assert list(sel.table.columns) == list(zero.table.columns)
    assert np.allclose(sel.table.delta, zero.table.delta) and np.allclose(
        sel.table.progress, zero.table.progress
    )


def test_random_keep_without_candidates_has_null_ratios():
    s = select([curve(0, [0.5])], RuleConfig("random_keep", horizon=1)).summary
    assert s["retained_ratio"] is None and s["random_ratio"] is None and s["random_ratio_source"] == "zero"
    s = select([curve(0, [0.5])], RuleConfig("random_keep", horizon=1, random_ratio=0.3)).summary
    assert s["random_ratio"] == 0.3 and s["random_ratio_source"] == "fixed"


def test_other_rules_leave_the_random_keys_null():
    s = select([ten_candidates()], RuleConfig("zero", horizon=1)).summary
    assert (s["random_ratio_source"], s["random_ratio"], s["random_seed"]) == (None, None, None)


@pytest.mark.parametrize("ratio", [0, 0.0, 1.5, -0.2, "half", "", True, float("nan"), None])
def test_bad_random_ratio_names_the_key(ratio):
    with pytest.raises(RuleError, match=r"curation.random_ratio must be 'zero' .* or a number in \(0, 1\]"):
        RuleConfig("random_keep", random_ratio=ratio)


def test_random_ratio_accepts_a_numeric_string_and_checks_the_seed():
    assert RuleConfig("random_keep", random_ratio="0.5").random_ratio == 0.5  # the CLI passes strings
    assert RuleConfig("random_keep", random_seed=np.int64(7)).random_seed == 7
    for seed in (-1, 1.5, None, True):
        with pytest.raises(RuleError, match=r"curation.random_seed must be an integer >= 0"):
            RuleConfig("random_keep", random_seed=seed)
