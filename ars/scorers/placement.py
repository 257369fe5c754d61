"""The per-goal placement terms of `eq:privileged-placement-score`, shared by the privileged scorers (pure).

Arrays are per frame (T+1,); positions (T+1, 3) in metres; frame 0 is the reset state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlacementParams:
    """Scoring constants, fixed before any training (metres)."""

    cap: float = 0.98
    reach_tolerance: float = 0.02  # R = 1 within this gripper–object distance
    near: float = 0.05  # full proximity weight for lifting within this distance ...
    far: float = 0.10  # ... falling to zero here
    lift_height: float = 0.05  # L = 1 at this height above reset
    down_tolerance: float = 0.01  # containment region extends this far below its lower face
    up_tolerance: float = 0.01  # and (ManiSkill's flat goal) this far above the resting height

    def __post_init__(self) -> None:
        if not 0 < self.near < self.far:
            raise ValueError(f"need 0 < near < far (metres), got near={self.near}, far={self.far}")
        if self.lift_height <= 0 or self.reach_tolerance < 0:
            raise ValueError("lift_height must be > 0 and reach_tolerance >= 0 (metres)")
        if not 0 < self.cap <= 1:
            raise ValueError(f"cap must lie in (0, 1], got {self.cap}")
        if self.down_tolerance < 0 or self.up_tolerance < 0:
            raise ValueError("down_tolerance and up_tolerance must be >= 0 (metres)")


def placement_score(r: np.ndarray, lift: np.ndarray, d: np.ndarray, cap: float = 0.98) -> np.ndarray:
    """u = min(cap, max(0.15 R + 0.35 L + 0.50 D, 0.35 L + 0.65 D)); arrays of equal shape in [0, 1]."""
    return np.minimum(cap, np.maximum(0.15 * r + 0.35 * lift + 0.50 * d, 0.35 * lift + 0.65 * d))


def reach_score(tcp: np.ndarray, obj: np.ndarray, params: PlacementParams) -> tuple[np.ndarray, np.ndarray]:
    """(R, proximity), each (T+1,) in [0, 1]: R is the gripper–object distance reduction relative to reset
    (1 within ``reach_tolerance``); proximity is 1 within ``near``, falling linearly to 0 at ``far``."""
    d_reach = np.linalg.norm(tcp - obj, axis=1)
    d0 = max(d_reach[0] - params.reach_tolerance, 1e-6)
    r = np.clip((d_reach[0] - d_reach) / d0, 0.0, 1.0)
    r = np.where(d_reach <= params.reach_tolerance, 1.0, r)
    proximity = np.clip((params.far - d_reach) / (params.far - params.near), 0.0, 1.0)
    return r, proximity


def lift_score(
    obj_z: np.ndarray, proximity: np.ndarray, grasped: np.ndarray, params: PlacementParams
) -> np.ndarray:
    """L (T+1,) in [0, 1]: height above reset over ``lift_height``, times proximity; once reached it holds
    while the object stays grasped (lowering a carried object onto its target is not lost progress)."""
    lift = np.clip((obj_z - obj_z[0]) / params.lift_height, 0.0, 1.0) * proximity
    for t in range(1, lift.size):
        if grasped[t] and grasped[t - 1]:
            lift[t] = max(lift[t], lift[t - 1])
    return lift
