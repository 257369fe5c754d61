"""Multi-goal privileged progress from recorded goal geometry (`app:privileged-progress`), pure.

A simulator recorder (LIBERO: :mod:`sim_eval.libero.goal_probe`) writes, per frame, one row of
``MAX_GOALS * GOAL_WIDTH`` floats (feature ``privileged.goals``): for each goal of the task, in the order
of the task's goal predicates, a block laid out as below. Unused blocks have kind 0. Metres and the
joint's own units (radians or metres).

    [0] kind: 0 unused, 1 placement, 2 articulation, 3 predicate only (a relation without geometry)
    [1] satisfied: the environment's goal predicate (0/1)
    placement:    [2:5] gripper position, [5:8] object position (world),
                  [8:11] object position in the target region's frame, [11:14] region lower corner,
                  [14:17] region upper corner (same frame), [17] gripper grasps the object (0/1)
    articulation: [2] joint position, [3] target range low, [4] target range high, [5] joint span

Per placement goal i: reaching R_i (gripper–object distance relative to reset), lifting L_i (object height
above reset, modulated by gripper proximity, held while the object stays grasped) and placement D_i
(3-D distance to the region, with a downward tolerance at its lower face, relative to reset) give
``u_i`` of `eq:privileged-placement-score`; per articulated goal, ``u_i`` is the reduction of the joint's
distance to its target range relative to reset, capped the same way. ``q_i = 1`` while the goal's
predicate holds and ``u_i`` otherwise; progress is the mean of ``q_i`` and the task-success check sets 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ars.scorers.placement import PlacementParams, lift_score, placement_score, reach_score

MAX_GOALS = 4
GOAL_WIDTH = 18
GOALS_FEATURE = "privileged.goals"

UNUSED, PLACEMENT, ARTICULATION, PREDICATE = 0, 1, 2, 3


@dataclass(frozen=True)
class GoalParams(PlacementParams):
    """Placement constants plus the normalisers used when a goal already holds at reset."""

    min_place_distance: float = 0.05  # metres: D's normaliser when the object starts in its region

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.min_place_distance <= 0:
            raise ValueError(f"min_place_distance must be > 0 metres, got {self.min_place_distance}")


def box_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Euclidean distance (N,) from points (N, 3) to axis-aligned boxes [lo, hi] (N, 3); 0 inside."""
    gap = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return np.linalg.norm(gap, axis=1)


def _relative_reduction(dist: np.ndarray, floor: float) -> np.ndarray:
    """1 - dist_t / dist_0, clipped to [0, 1]; ``floor`` normalises when dist_0 is 0."""
    ref = dist[0] if dist[0] > 0 else floor
    return np.clip(1.0 - dist / ref, 0.0, 1.0)


def placement_goal(block: np.ndarray, params: GoalParams) -> np.ndarray:
    """u (T+1,) for one placement goal block (T+1, GOAL_WIDTH), before the predicate override."""
    tcp, obj = block[:, 2:5], block[:, 5:8]
    local, lo, hi = block[:, 8:11], block[:, 11:14].copy(), block[:, 14:17]
    grasped = block[:, 17] > 0.5
    lo[:, 2] -= params.down_tolerance
    r, proximity = reach_score(tcp, obj, params)
    lift = lift_score(obj[:, 2], proximity, grasped, params)
    d = _relative_reduction(box_distance(local, lo, hi), params.min_place_distance)
    return placement_score(r, lift, d, params.cap)


def articulation_goal(block: np.ndarray, params: GoalParams) -> np.ndarray:
    """u (T+1,) for one articulated goal block: reduction of the joint's distance to its target range."""
    q, lo, hi, span = block[:, 2], block[:, 3], block[:, 4], block[:, 5]
    dist = np.maximum(np.maximum(lo - q, q - hi), 0.0)
    floor = float(span[0]) if span[0] > 0 else 1.0
    return np.minimum(params.cap, _relative_reduction(dist, floor))


def goals_progress(goals: np.ndarray, success: np.ndarray, params: GoalParams | None = None) -> np.ndarray:
    """Progress (T+1,) in [0, 1].

    Args:
        goals: (T+1, MAX_GOALS * GOAL_WIDTH) recorded goal blocks (layout above).
        success: (T+1,) task-success check per frame.

    Raises:
        ValueError: the width is wrong, or no goal is recorded.
    """
    params = params or GoalParams()
    goals = np.asarray(goals, dtype=np.float64)
    if goals.ndim != 2 or goals.shape[1] % GOAL_WIDTH:
        raise ValueError(f"goal features must be (T+1, k*{GOAL_WIDTH}), got shape {goals.shape}")
    blocks = goals.reshape(goals.shape[0], -1, GOAL_WIDTH)
    scores = []
    for g in range(blocks.shape[1]):
        block = blocks[:, g]
        kind = int(round(block[0, 0]))
        if kind == UNUSED:
            continue
        satisfied = block[:, 1] > 0.5
        if kind == PLACEMENT:
            u = placement_goal(block, params)
        elif kind == ARTICULATION:
            u = articulation_goal(block, params)
        elif kind == PREDICATE:
            u = np.zeros(block.shape[0])
        else:
            raise ValueError(
                f"goal {g} has unknown kind {kind}; known: 1 placement, 2 articulation, 3 predicate"
            )
        scores.append(np.where(satisfied, 1.0, u))
    if not scores:
        raise ValueError("no goal recorded (every goal block has kind 0)")
    p = np.mean(scores, axis=0)
    return np.where(np.asarray(success, dtype=bool), 1.0, p)
