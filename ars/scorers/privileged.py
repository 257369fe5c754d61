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
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ars.scorers.base import EpisodeScore
from ars.trajectory import Trajectory, TrajectoryError


@dataclass(frozen=True)
class PlacementParams:
    """Scoring constants, fixed before any training (metres)."""

    cap: float = 0.98
    reach_tolerance: float = 0.02  # R = 1 within this gripper–object distance
    near: float = 0.05  # full proximity weight for lifting within this distance ...
    far: float = 0.10  # ... falling to zero here
    lift_height: float = 0.05  # L = 1 at this height above reset
    down_tolerance: float = 0.01  # containment region extends this far below the resting height
    up_tolerance: float = 0.01  # and this far above it

    def __post_init__(self) -> None:
        if not 0 < self.near < self.far:
            raise ValueError(f"need 0 < near < far (metres), got near={self.near}, far={self.far}")
        if self.lift_height <= 0 or self.reach_tolerance < 0:
            raise ValueError("lift_height must be > 0 and reach_tolerance >= 0 (metres)")
        if not 0 < self.cap <= 1:
            raise ValueError(f"cap must lie in (0, 1], got {self.cap}")


def placement_score(r: np.ndarray, lift: np.ndarray, d: np.ndarray, cap: float = 0.98) -> np.ndarray:
    """u = min(cap, max(0.15 R + 0.35 L + 0.50 D, 0.35 L + 0.65 D)); arrays of equal shape in [0, 1]."""
    return np.minimum(cap, np.maximum(0.15 * r + 0.35 * lift + 0.50 * d, 0.35 * lift + 0.65 * d))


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
    params: PlacementParams = PlacementParams(),
) -> np.ndarray:
    """Progress (T+1,) in [0, 1] for one pick-and-place goal.

    Args:
        tcp, obj, goal: (T+1, 3) gripper, object centre and goal-disc centre positions.
        radius, rest_z: (T+1,) goal radius and the object's resting centre height.
        grasped, placed, success: (T+1,) booleans: grasp flag, containment predicate, task success.
    """
    grasped, placed, success = (np.asarray(a, dtype=bool) for a in (grasped, placed, success))
    d_reach = np.linalg.norm(tcp - obj, axis=1)
    d0 = max(d_reach[0] - params.reach_tolerance, 1e-6)
    r = np.clip((d_reach[0] - d_reach) / d0, 0.0, 1.0)
    r = np.where(d_reach <= params.reach_tolerance, 1.0, r)

    proximity = np.clip((params.far - d_reach) / (params.far - params.near), 0.0, 1.0)
    lift_now = np.clip((obj[:, 2] - obj[0, 2]) / params.lift_height, 0.0, 1.0) * proximity
    lift = lift_now.copy()
    for t in range(1, lift.size):  # lifting, once reached, holds while the object stays grasped
        if grasped[t] and grasped[t - 1]:
            lift[t] = max(lift[t], lift[t - 1])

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
    """Scores a trajectory from its recorded simulator state (no model). Needs the privileged.* features
    of the ManiSkill demo data and a success feature (default ``next.success``)."""

    name = "privileged"
    version = "1"

    def __init__(self, success_feature: str = "next.success", **params: float):
        known = set(PlacementParams.__dataclass_fields__)
        unknown = sorted(set(params) - known)
        if unknown:
            raise ValueError(
                f"unknown parameter(s) {unknown}; accepted: success_feature, {', '.join(sorted(known))}"
            )
        self.success_feature = success_feature
        self.params = PlacementParams(**{k: float(v) for k, v in params.items()})

    def provenance(self) -> dict:
        return {
            "scorer": self.name,
            "version": self.version,
            "success_feature": self.success_feature,
            "params": asdict(self.params),
        }

    def score(self, trajectory: Trajectory) -> EpisodeScore:
        try:
            f = {name: trajectory.feature(name) for name in (*FEATURES, self.success_feature)}
        except TrajectoryError as e:
            raise TrajectoryError(
                f"{e}. The privileged scorer needs simulator state recorded per frame "
                f"({', '.join(FEATURES)}); "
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
            f[self.success_feature][:, 0] > 0.5,
            self.params,
        )
        return EpisodeScore.dense(trajectory.key.index, p, self.provenance())
