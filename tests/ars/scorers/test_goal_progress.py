"""Multi-goal privileged progress (app:privileged-progress) on hand-made goal blocks."""

import numpy as np
import pytest

from ars.data.trajectory import Trajectory, TrajectoryError
from ars.scorers import make_scorer
from ars.scorers.goal_progress import (
    ARTICULATION,
    GOAL_WIDTH,
    GOALS_FEATURE,
    MAX_GOALS,
    PLACEMENT,
    PREDICATE,
    GoalParams,
    box_distance,
    goals_progress,
)


def placement_block(obj_x: np.ndarray, satisfied=None, tcp_x=None, obj_z=None, grasped=None) -> np.ndarray:
    """A placement goal along x: region box x in [0.4, 0.5], y, z in [-0.05, 0.05] (local = world)."""
    n = obj_x.size
    b = np.zeros((n, GOAL_WIDTH))
    b[:, 0] = PLACEMENT
    b[:, 1] = 0 if satisfied is None else satisfied
    obj = np.zeros((n, 3))
    obj[:, 0] = obj_x
    obj[:, 2] = 0.0 if obj_z is None else obj_z
    tcp = (
        obj + np.array([0.0, 0.0, 0.30])
        if tcp_x is None
        else np.stack([tcp_x, 0 * tcp_x, 0 * tcp_x + 0.3], 1)
    )
    b[:, 2:5], b[:, 5:8], b[:, 8:11] = tcp, obj, obj
    b[:, 11:14] = [0.4, -0.05, -0.05]
    b[:, 14:17] = [0.5, 0.05, 0.05]
    b[:, 17] = 0 if grasped is None else grasped
    return b


def joint_block(q: np.ndarray, lo=0.0, hi=0.01, span=0.17, satisfied=None) -> np.ndarray:
    b = np.zeros((q.size, GOAL_WIDTH))
    b[:, 0] = ARTICULATION
    b[:, 1] = 0 if satisfied is None else satisfied
    b[:, 2], b[:, 3], b[:, 4], b[:, 5] = q, lo, hi, span
    return b


def row(*blocks: np.ndarray) -> np.ndarray:
    n = blocks[0].shape[0]
    out = np.zeros((n, MAX_GOALS, GOAL_WIDTH))
    for i, b in enumerate(blocks):
        out[:, i] = b
    return out.reshape(n, -1)


def test_box_distance_is_zero_inside_and_euclidean_outside():
    lo, hi = np.zeros((3, 3)), np.ones((3, 3))
    p = np.array([[0.5, 0.5, 0.5], [2.0, 0.5, 0.5], [2.0, 3.0, 0.5]])
    np.testing.assert_allclose(box_distance(p, lo, hi), [0.0, 1.0, np.sqrt(1 + 4)])


def test_placement_distance_term_with_the_gripper_far_away():
    # The gripper stays 30 cm above the object: R = 0 (it does not get closer), proximity 0 so L = 0.
    # The object slides from x = 0 (0.4 m from the region) to 0.2 and 0.3: D = 0.5 and 0.75, so
    # u = max(0.5 D, 0.65 D) = 0.65 D.
    x = np.array([0.0, 0.2, 0.3])
    p = goals_progress(row(placement_block(x)), np.zeros(3, bool))
    np.testing.assert_allclose(p, [0.0, 0.65 * 0.5, 0.65 * 0.75])


def test_cap_until_the_predicate_then_one_and_success_sets_one():
    x = np.array([0.0, 0.45, 0.45, 0.45])  # inside the region from frame 1: D = 1
    tcp_x = x.copy()  # the gripper holds it: R = 1 ...
    z = np.array([0.0, 0.05, 0.05, 0.05])  # ... lifted 5 cm (L = 1): raw u = 1, capped at 0.98
    sat = np.array([0, 0, 1, 0])  # the containment predicate holds at frame 2 only
    b = placement_block(x, satisfied=sat, tcp_x=tcp_x, obj_z=z)
    b[:, 2:5] = b[:, 5:8]  # gripper at the object centre
    p = goals_progress(row(b), np.array([0, 0, 0, 1], bool))
    # Frame 0: the gripper already touches the object (R = 1): 0.15 R = 0.15.
    np.testing.assert_allclose(p, [0.15, 0.98, 1.0, 1.0])


def test_downward_tolerance_at_the_region_lower_face():
    # Region z in [-0.05, 0.05]; an object 0.8 cm below the lower face is inside with the 1 cm default.
    x = np.array([0.0, 0.45])
    z = np.array([0.0, -0.058])
    default = goals_progress(row(placement_block(x, obj_z=z)), np.zeros(2, bool))
    strict = goals_progress(row(placement_block(x, obj_z=z)), np.zeros(2, bool), GoalParams(down_tolerance=0))
    assert default[1] == pytest.approx(0.65)  # D = 1
    assert strict[1] < default[1]


def test_articulated_goal_is_the_joint_distance_reduction_to_its_target_range():
    # Drawer from -0.16 (open) to the closed range [0, 0.01]: distance 0.16 -> 0.08 -> 0.0016 -> 0.
    q = np.array([-0.16, -0.08, -0.0016, 0.005])
    sat = np.array([0, 0, 0, 1])
    p = goals_progress(row(joint_block(q, satisfied=sat)), np.zeros(4, bool))
    np.testing.assert_allclose(p, [0.0, 0.5, 0.98, 1.0])  # 0.99 capped at 0.98; the predicate sets 1


def test_goals_are_averaged_and_predicate_only_goals_count_zero_or_one():
    q = np.array([-0.16, -0.08])
    other = np.zeros((2, GOAL_WIDTH))
    other[:, 0] = PREDICATE
    other[:, 1] = [0, 1]
    p = goals_progress(row(joint_block(q), other), np.zeros(2, bool))
    np.testing.assert_allclose(p, [0.0, (0.5 + 1.0) / 2])


def test_a_goal_undone_after_holding_at_reset_uses_its_normaliser():
    # The joint starts inside its target range (predicate true), then leaves it by half its span.
    q = np.array([0.005, -0.075])
    p = goals_progress(row(joint_block(q, span=0.15, satisfied=np.array([1, 0]))), np.zeros(2, bool))
    np.testing.assert_allclose(p, [1.0, 0.5])


def test_bad_goal_arrays_are_named():
    with pytest.raises(ValueError, match="no goal recorded"):
        goals_progress(np.zeros((3, MAX_GOALS * GOAL_WIDTH)), np.zeros(3, bool))
    with pytest.raises(ValueError, match=f"k\\*{GOAL_WIDTH}"):
        goals_progress(np.zeros((3, 5)), np.zeros(3, bool))
    bad = np.zeros((2, GOAL_WIDTH))
    bad[:, 0] = 7
    with pytest.raises(ValueError, match="unknown kind 7"):
        goals_progress(row(bad), np.zeros(2, bool))
    with pytest.raises(ValueError, match="min_place_distance"):
        GoalParams(min_place_distance=0)


def test_privileged_scorer_reads_goal_blocks_when_the_dataset_has_them():
    q = np.array([-0.16, -0.08, -0.04])
    frames = np.zeros((3, 8, 8, 3), np.uint8)
    feats = {GOALS_FEATURE: row(joint_block(q)), "next.success": np.zeros((3, 1))}
    traj = Trajectory.from_frames(frames, "close the drawer", features=feats)
    score = make_scorer("privileged").score(traj)
    np.testing.assert_allclose(score.progress, [0.0, 0.5, 0.75])
    assert score.provenance["params"]["min_place_distance"] == 0.05
    with pytest.raises(TrajectoryError, match="privileged.goals, or the pick-and-place features"):
        make_scorer("privileged").score(
            Trajectory.from_frames(frames, "x", features={"next.success": feats["next.success"]})
        )
