"""Success predicates of ArsPickPlace on plain arrays (pure; the env feeds them simulator state).

Inputs broadcast over leading batch dims: positions (..., 3) in metres, world frame; speeds (...,)
in m/s. Outputs are boolean arrays of the batch shape.
"""

from __future__ import annotations

import numpy as np

REST_HEIGHT_TOL = 0.005  # m: |centre z - rest z| within this counts as standing on the table.
REST_SPEED = 0.05  # m/s: slower than this counts as at rest.


def inside_goal(obj_pos: np.ndarray, goal_pos: np.ndarray, radius: float | np.ndarray) -> np.ndarray:
    """The object's centre lies within ``radius`` of the goal centre in xy."""
    d = np.asarray(obj_pos)[..., :2] - np.asarray(goal_pos)[..., :2]
    return np.linalg.norm(d, axis=-1) <= radius


def resting_on_table(obj_pos: np.ndarray, rest_z: float | np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Standing upright on the table (centre at its rest height) and not moving."""
    z = np.asarray(obj_pos)[..., 2]
    return (np.abs(z - rest_z) <= REST_HEIGHT_TOL) & (np.asarray(speed) <= REST_SPEED)


def placed(
    obj_pos: np.ndarray,
    goal_pos: np.ndarray,
    radius: float | np.ndarray,
    rest_z: float | np.ndarray,
    speed: np.ndarray,
) -> np.ndarray:
    """Containment: inside the goal radius (xy) and resting on the table."""
    return inside_goal(obj_pos, goal_pos, radius) & resting_on_table(obj_pos, rest_z, speed)


def succeeded(is_placed: np.ndarray, is_grasped: np.ndarray) -> np.ndarray:
    """Task success: the target is placed and the gripper has let go of it."""
    return np.asarray(is_placed, dtype=bool) & ~np.asarray(is_grasped, dtype=bool)
