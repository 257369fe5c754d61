"""Pure math that turns a desired TCP pose into a ``pd_ee_delta_pose`` action (no simulator).

Conventions: positions in metres, world frame (the Panda's base frame is only translated from it,
so root-frame deltas equal world deltas); quaternions are (w, x, y, z). The gripper points down
(TCP z along world -z); its *yaw* is the heading of the TCP x axis in the table plane, and the
fingers close along the TCP y axis.

The action is ManiSkill's normalised 7-vector [dx, dy, dz, drx, dry, drz, gripper] in [-1, 1]:
``POS_SCALE`` metres and ``ROT_SCALE`` radians per unit, gripper +1 open, -1 closed.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

POS_SCALE = 0.1  # m per unit action (the Panda controller's pos bound)
ROT_SCALE = 0.1  # rad per unit action (norm-clipped)
# ManiSkill 3.0.1 scales the rotation part by its *lower* bound (-0.1): a positive command turns
# the gripper the negative way. Measured: +0.5 about z -> -0.03 rad about world z per step.
ROT_SIGN = -1.0
# The arm covers ~65 % of a commanded delta within one 0.1 s control step; this gain makes the
# closed loop settle in a few steps without overshoot.
POS_GAIN = 1.5
ROT_GAIN = 1.3
GRIPPER_OPEN = 1.0
GRIPPER_CLOSED = -1.0

_DOWN = Rotation.from_euler("x", np.pi)  # TCP z along world -z, TCP x along world +x


def down_rotation(yaw: float) -> Rotation:
    """Orientation of a downward-pointing gripper whose TCP x axis has heading ``yaw`` (rad)."""
    return Rotation.from_euler("z", yaw) * _DOWN


def quat_to_rotation(quat_wxyz: np.ndarray) -> Rotation:
    return Rotation.from_quat(np.asarray(quat_wxyz, dtype=float), scalar_first=True)


def gripper_yaw(quat_wxyz: np.ndarray) -> float:
    """Heading (rad) of the TCP x axis projected on the table plane."""
    x_axis = quat_to_rotation(quat_wxyz).apply([1.0, 0.0, 0.0])
    return float(np.arctan2(x_axis[1], x_axis[0]))


def object_yaw(quat_wxyz: np.ndarray) -> float:
    """Heading (rad) of an object's x axis on the table plane."""
    return gripper_yaw(quat_wxyz)


def wrap_angle(a: float) -> float:
    """Angle wrapped into [-pi, pi)."""
    return float((a + np.pi) % (2 * np.pi) - np.pi)


def grasp_yaw(obj_yaw: float, yaw_period: float, current_yaw: float) -> float:
    """Gripper yaw that closes the fingers across an object's x side, nearest to ``current_yaw``.

    The fingers close along TCP y, so TCP y must lie along the object's x axis: yaw = obj_yaw +
    pi/2 (mod ``yaw_period``). Round objects (``yaw_period`` 0) keep the current yaw.
    """
    if yaw_period <= 0:
        return current_yaw
    base = obj_yaw + np.pi / 2
    k = np.round((current_yaw - base) / yaw_period)
    return wrap_angle(base + k * yaw_period)


def pose_action(
    tcp_pos: np.ndarray,
    tcp_quat: np.ndarray,
    target_pos: np.ndarray,
    target_yaw: float,
    gripper: float,
    max_step: float = 0.06,
) -> np.ndarray:
    """(7,) float32 action that moves the TCP toward ``target_pos`` with a downward gripper.

    ``max_step`` (m) caps the commanded translation per control step.
    """
    err = np.asarray(target_pos, dtype=float) - np.asarray(tcp_pos, dtype=float)
    err = err * POS_GAIN
    norm = np.linalg.norm(err)
    if norm > max_step:
        err = err * (max_step / norm)
    pos = np.clip(err / POS_SCALE, -1.0, 1.0)
    rot_err = (down_rotation(target_yaw) * quat_to_rotation(tcp_quat).inv()).as_rotvec()
    rot = ROT_SIGN * ROT_GAIN * rot_err / ROT_SCALE
    rot_norm = np.linalg.norm(rot)
    if rot_norm > 1.0:
        rot = rot / rot_norm
    return np.concatenate([pos, rot, [gripper]]).astype(np.float32)


def at_position(tcp_pos: np.ndarray, target_pos: np.ndarray, tol: float) -> bool:
    """Whether the TCP is within ``tol`` metres of ``target_pos``."""
    return bool(np.linalg.norm(np.asarray(target_pos) - np.asarray(tcp_pos)) <= tol)
