"""Privileged progress from simulator state (`app:privileged-progress`, `eq:privileged-placement-score`).

For each placement goal i, normalised reaching R_i, lifting L_i and placement D_i scores in [0, 1] give

    u_i = min(0.98, max(0.15 R_i + 0.35 L_i + 0.50 D_i, 0.35 L_i + 0.65 D_i))

and q_i = 1 once the goal's containment predicate holds, u_i otherwise. Progress is the mean of q_i, and
the task-success check sets it to 1. This module is pure: arrays in, arrays out. Positions are metres.

ManiSkill pick-and-place mapping (the embedded demo scene, one goal): R from the gripper–object distance
relative to reset; L from the object's height above its reset height, modulated by gripper proximity, and
counted as reached while the object stays in hand (the target is flat on the table, so lowering the object
onto it must not read as lost progress); D from the 3-D distance of the object's centre to the containment
region (the goal disc's footprint at resting height, with a 1 cm downward tolerance) relative to reset.

Multi-goal datasets (LIBERO, recorded by ``sim_eval.datagen.libero_collect``) carry ``privileged.goals``
instead, scored by :func:`ars.scorers.goal_progress.goals_progress`; the scorer picks whichever the
dataset has.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory, TrajectoryError
from ars.scorers.goal_progress import GOALS_FEATURE, GoalParams, goals_progress
from ars.scorers.placement import PlacementParams, lift_score, placement_score, reach_score


def region_distance(
    obj: np.ndarray, goal: np.ndarray, radius: np.ndarray, rest_z: np.ndarray, down: float, up: float
) -> np.ndarray:
    """3-D distance (T+1,) from object centres (T+1, 3) to the region {|xy − goal_xy| ≤ radius,
    rest_z − down ≤ z ≤ rest_z + up}; 0 inside."""
    radial = np.maximum(np.linalg.norm(obj[:, :2] - goal[:, :2], axis=1) - radius, 0.0)
    below = np.maximum((rest_z - down) - obj[:, 2], 0.0)
    above = np.maximum(obj[:, 2] - (rest_z + up), 0.0)
    return np.sqrt(radial**2 + (below + above) ** 2)


def pick_place_progress(
    tcp: np.ndarray,
    obj: np.ndarray,
    goal: np.ndarray,
    radius: np.ndarray,
    rest_z: np.ndarray,
    grasped: np.ndarray,
    placed: np.ndarray,
    success: np.ndarray,
    params: PlacementParams | None = None,
) -> np.ndarray:
    """Progress (T+1,) in [0, 1] for one pick-and-place goal.

    Args:
        tcp, obj, goal: (T+1, 3) gripper, object centre and goal-disc centre positions.
        radius, rest_z: (T+1,) goal radius and the object's resting centre height.
        grasped, placed, success: (T+1,) booleans: grasp flag, containment predicate, task success.
    """
    params = params or PlacementParams()
    grasped, placed, success = (np.asarray(a, dtype=bool) for a in (grasped, placed, success))
    r, proximity = reach_score(tcp, obj, params)
    lift = lift_score(obj[:, 2], proximity, grasped, params)

    dist = region_distance(obj, goal, radius, rest_z, params.down_tolerance, params.up_tolerance)
    d = np.clip(1.0 - dist / dist[0], 0.0, 1.0) if dist[0] > 0 else np.ones_like(dist)

    q = np.where(placed, 1.0, placement_score(r, lift, d, params.cap))
    return np.where(success, 1.0, q)


FEATURES = (
    "privileged.tcp_pos",
    "privileged.object_pos",
    "privileged.goal_pos",
    "privileged.goal_radius",
    "privileged.object_rest_z",
    "privileged.is_grasped",
    "privileged.is_placed",
)


class PrivilegedScorer:
    """Scores a trajectory from its recorded simulator state (no model): the goal blocks of a multi-goal
    recording (``privileged.goals``, LIBERO) or the pick-and-place features of the ManiSkill demo data,
    plus a success feature (default ``next.success``)."""

    name = "privileged"
    version = "2"

    def __init__(self, success_feature: str = "next.success", **params: float):
        known = set(GoalParams.__dataclass_fields__)
        unknown = sorted(set(params) - known)
        if unknown:
            raise ValueError(
                f"unknown parameter(s) {unknown}; accepted: success_feature, {', '.join(sorted(known))}"
            )
        self.success_feature = success_feature
        self.params = GoalParams(**{k: float(v) for k, v in params.items()})

    def provenance(self) -> dict:
        return {
            "scorer": self.name,
            "version": self.version,
            "success_feature": self.success_feature,
            "params": asdict(self.params),
        }

    def score(self, trajectory: Trajectory) -> EpisodeScore:
        try:
            success = trajectory.feature(self.success_feature)[:, 0] > 0.5
        except TrajectoryError as e:
            raise TrajectoryError(
                f"{e}. The privileged scorer needs a per-frame success feature; set "
                "curation.scorer.params.success_feature"
            ) from None
        try:
            goals = trajectory.feature(GOALS_FEATURE)
        except TrajectoryError:
            goals = None
        if goals is not None:
            try:
                p = goals_progress(goals, success, self.params)
            except ValueError as e:
                raise TrajectoryError(f"{trajectory.key}: {GOALS_FEATURE}: {e}") from None
            return EpisodeScore.dense(trajectory.key.index, p, self.provenance())
        try:
            f = {name: trajectory.feature(name) for name in FEATURES}
        except TrajectoryError as e:
            raise TrajectoryError(
                f"{e}. The privileged scorer needs simulator state recorded per frame "
                f"({GOALS_FEATURE}, or the pick-and-place features {', '.join(FEATURES)}); "
                "use a scorer that reads video (e.g. curation=ars) for this dataset"
            ) from None
        p = pick_place_progress(
            f["privileged.tcp_pos"],
            f["privileged.object_pos"],
            f["privileged.goal_pos"],
            f["privileged.goal_radius"][:, 0],
            f["privileged.object_rest_z"][:, 0],
            f["privileged.is_grasped"][:, 0] > 0.5,
            f["privileged.is_placed"][:, 0] > 0.5,
            success,
            self.params,
        )
        return EpisodeScore.dense(trajectory.key.index, p, self.provenance())
