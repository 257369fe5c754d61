"""Privileged progress (eq:privileged-placement-score) on hand-made states, and the scorer on a fixture."""

import numpy as np
import pytest

from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec
from ars.scorers import UnknownScorer, make_scorer
from ars.scorers.placement import PlacementParams, placement_score
from ars.scorers.privileged import pick_place_progress, region_distance


def test_placement_score_formula_and_cap():
    r, lift, d = (
        np.array([1.0, 0.0, 1.0, 0.2]),
        np.array([0.0, 1.0, 1.0, 0.0]),
        np.array([0.0, 0.0, 1.0, 0.8]),
    )
    u = placement_score(r, lift, d)
    # [0.15, 0.35, min(0.98, 1.0), max(0.15*.2 + .5*.8, .65*.8) = 0.52]
    assert np.allclose(u, [0.15, 0.35, 0.98, 0.52])


def test_region_distance_has_one_centimetre_downward_tolerance():
    goal = np.zeros((3, 3))
    obj = np.array([[0.0, 0.0, 0.015], [0.0, 0.0, 0.005], [0.05, 0.0, 0.02]])
    d = region_distance(obj, goal, np.full(3, 0.03), np.full(3, 0.02), down=0.01, up=0.01)
    assert d[0] == 0.0  # 5 mm below resting height: inside the tolerance
    assert d[1] == pytest.approx(0.005)  # 15 mm below: 5 mm outside
    assert d[2] == pytest.approx(0.02)  # 2 cm outside the radius


def _episode(n=8):
    tcp = np.tile([0.0, 0.1, 0.2], (n, 1)).astype(float)
    obj = np.tile([0.0, 0.1, 0.02], (n, 1)).astype(float)
    goal = np.tile([0.0, -0.1, 0.0], (n, 1)).astype(float)
    z = np.zeros(n, bool)
    return tcp, obj, goal, np.full(n, 0.03), np.full(n, 0.02), z.copy(), z.copy(), z.copy()


def test_reset_state_is_zero_and_reaching_raises_progress():
    tcp, obj, goal, rad, rest, g, pl, s = _episode()
    tcp[1:] = obj[1:] + [0, 0, 0.01]  # gripper reaches the object
    p = pick_place_progress(tcp, obj, goal, rad, rest, g, pl, s)
    assert p[0] == pytest.approx(0.0)
    assert p[1] == pytest.approx(0.15)  # R = 1, L = D = 0


def test_lift_holds_while_grasped_so_lowering_onto_target_is_not_a_loss():
    tcp, obj, goal, rad, rest, g, pl, s = _episode(6)
    lifted = [0.0, 0.1, 0.1]
    over_goal_high = [0.0, -0.1, 0.1]
    over_goal_low = [0.0, -0.1, 0.03]
    for t, pos in [(1, lifted), (2, over_goal_high), (3, over_goal_low)]:
        obj[t] = pos
        tcp[t] = pos
        g[t] = True
    p = pick_place_progress(tcp, obj, goal, rad, rest, g, pl, s)
    assert p[1] > 0.15 and p[2] > p[1]
    assert p[3] >= p[2]  # lowering keeps L (still grasped) and brings D up


def test_containment_sets_one_and_success_sets_one():
    tcp, obj, goal, rad, rest, g, pl, s = _episode(4)
    pl[2] = True
    s[3] = True
    p = pick_place_progress(tcp, obj, goal, rad, rest, g, pl, s)
    assert p[2] == 1.0 and p[3] == 1.0 and p[1] < 0.98


def test_drop_during_transport_loses_progress():
    tcp, obj, goal, rad, rest, g, pl, s = _episode(4)
    obj[1] = tcp[1] = [0.0, 0.0, 0.12]
    g[1] = True
    obj[2] = [0.0, 0.0, 0.02]  # dropped halfway: lies on the table, gripper above
    tcp[2] = [0.0, 0.0, 0.12]
    p = pick_place_progress(tcp, obj, goal, rad, rest, g, pl, s)
    assert p[2] < p[1]
    assert p[2] > 0  # partial placement progress remains


def test_never_exceeds_cap_before_placement():
    tcp, obj, goal, rad, rest, g, pl, s = _episode(3)
    obj[1:] = tcp[1:] = [0.0, -0.1, 0.025]  # held at the goal, resting height, not yet placed
    g[1:] = True
    p = pick_place_progress(tcp, obj, goal, rad, rest, g, pl, s, PlacementParams())
    assert p.max() <= 0.98


def test_scorer_on_fixture_episodes(tiny_data):
    part = LeRobotEpisodes(
        DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]), "observation.images.main", OutcomeSpec()
    )
    scorer = make_scorer("privileged")
    ok = scorer.score(part.open(0))
    assert ok.frames == list(range(30)) and ok.progress[-1] == 1.0 and ok.progress[0] == 0.0
    fail = scorer.score(part.open(1))
    assert max(fail.progress) < 1.0 and fail.progress[-1] < max(fail.progress)
    assert ok.provenance["scorer"] == "privileged" and "params" in ok.provenance


def test_unknown_scorer_lists_known_names():
    with pytest.raises(
        UnknownScorer, match="known scorers: ars, distilled, external, gvl, privileged, topreward"
    ):
        make_scorer("robometer")
