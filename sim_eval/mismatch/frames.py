"""Which control steps become recorded frames (pure): only steps where the scene advanced, about
``frames`` of them evenly spread, the first and the last always kept. Positions in metres."""

from __future__ import annotations

import numpy as np

MOVE_TOL = 0.002  # metres of gripper or object motion that count as change
FINGER_TOL = 0.0005  # metres of finger travel that count as change (closing and opening the gripper)


def advancing_steps(tcp: np.ndarray, fingers: np.ndarray, obj: np.ndarray) -> list[int]:
    """Steps (of N) that differ from the previously kept one: the gripper or the object moved by more
    than ``MOVE_TOL`` or a finger by more than ``FINGER_TOL``; step 0 is kept.

    Args:
        tcp, obj: (N, 3) gripper and object positions per control step; fingers: (N, 2) joint positions.
    """
    kept = [0]
    for t in range(1, len(tcp)):
        k = kept[-1]
        if (
            np.linalg.norm(tcp[t] - tcp[k]) > MOVE_TOL
            or np.linalg.norm(obj[t] - obj[k]) > MOVE_TOL
            or np.abs(fingers[t] - fingers[k]).max() > FINGER_TOL
        ):
            kept.append(t)
    return kept


def select_frames(steps: list[int], frames: int) -> list[int]:
    """Every k-th of ``steps`` with k = round(len / frames) (at least 1), plus the last step."""
    if frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames}")
    stride = max(1, round(len(steps) / frames))
    out = list(steps[::stride])
    if out[-1] != steps[-1]:
        out.append(steps[-1])
    return out
