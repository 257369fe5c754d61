"""The features contract of the ManiSkill demo datasets (pure data; other packages rely on the names).

Frame k's observation and privileged values are taken *before* action k is applied; frame 0 is the
reset state and the last frame is the state after the last action (its action is zeros). Positions
are metres in the world frame (table top at z = 0), quaternions (w, x, y, z).
"""

from __future__ import annotations

# One frame per control step: the env runs physics at 100 Hz and control at FPS (see scene.py).
FPS = 10

IMAGE_KEY = "observation.images.main"
STATE_KEY = "observation.state"
ACTION_KEY = "action"
SUCCESS_KEY = "next.success"

STATE_NAMES = [
    "tcp_x",
    "tcp_y",
    "tcp_z",
    "tcp_qw",
    "tcp_qx",
    "tcp_qy",
    "tcp_qz",
    "finger_left",
    "finger_right",
]
ACTION_NAMES = ["dx", "dy", "dz", "drx", "dry", "drz", "gripper"]

# name -> (shape, axis names); all float32.
PRIVILEGED: dict[str, tuple[tuple[int, ...], list[str] | None]] = {
    "privileged.tcp_pos": ((3,), ["x", "y", "z"]),
    "privileged.object_pos": ((3,), ["x", "y", "z"]),
    "privileged.object_quat": ((4,), ["qw", "qx", "qy", "qz"]),
    "privileged.other_pos": ((3,), ["x", "y", "z"]),
    "privileged.other_quat": ((4,), ["qw", "qx", "qy", "qz"]),
    "privileged.goal_pos": ((3,), ["x", "y", "z"]),
    "privileged.goal_radius": ((1,), None),
    "privileged.object_rest_z": ((1,), None),
    "privileged.is_grasped": ((1,), None),
    "privileged.is_placed": ((1,), None),
}
# ``next.success`` is stored as bool (LeRobot 0.6.1 accepts it; items come back as torch.bool).
SUCCESS_DTYPE = "bool"

NUMERIC_KEYS: tuple[str, ...] = (STATE_KEY, ACTION_KEY, *PRIVILEGED, SUCCESS_KEY)


def lerobot_features(image_size: int) -> dict[str, dict]:
    """The ``features`` argument of ``LeRobotDataset.create`` for square ``image_size`` frames."""
    feats: dict[str, dict] = {
        IMAGE_KEY: {
            "dtype": "video",
            "shape": (image_size, image_size, 3),
            "names": ["height", "width", "channels"],
        },
        STATE_KEY: {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": list(STATE_NAMES)},
        ACTION_KEY: {"dtype": "float32", "shape": (len(ACTION_NAMES),), "names": list(ACTION_NAMES)},
    }
    for key, (shape, names) in PRIVILEGED.items():
        feats[key] = {"dtype": "float32", "shape": shape, "names": names}
    feats[SUCCESS_KEY] = {"dtype": SUCCESS_DTYPE, "shape": (1,), "names": None}
    return feats
