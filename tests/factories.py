"""Tiny synthetic LeRobot datasets for tests (made with LeRobot's own writer; no simulator).

Frames are solid colours whose red channel encodes the frame index (value = 10 * index mod 250), so a
test can tell which original frame it decoded. Privileged features follow the ManiSkill demo contract.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

CAMERA = "observation.images.main"
TASK_A = "pick up the red cube and place it on the target"
TASK_B = "pick up the blue sphere and place it on the target"
PRIVILEGED = {
    "privileged.tcp_pos": 3,
    "privileged.object_pos": 3,
    "privileged.object_quat": 4,
    "privileged.other_pos": 3,
    "privileged.other_quat": 4,
    "privileged.goal_pos": 3,
    "privileged.goal_radius": 1,
    "privileged.object_rest_z": 1,
    "privileged.is_grasped": 1,
    "privileged.is_placed": 1,
}


def features(image_size: int = 32) -> dict:
    f = {
        CAMERA: {
            "dtype": "video",
            "shape": (image_size, image_size, 3),
            "names": ["height", "width", "channels"],
        },
        "observation.state": {"dtype": "float32", "shape": (9,), "names": None},
        "action": {"dtype": "float32", "shape": (7,), "names": None},
        "next.success": {"dtype": "bool", "shape": (1,), "names": None},
    }
    for k, d in PRIVILEGED.items():
        f[k] = {"dtype": "float32", "shape": (d,), "names": None}
    return f


def frame_value(i: int) -> int:
    return (10 * i) % 250


def pick_place_states(n: int, success: bool) -> dict[str, np.ndarray]:
    """A scripted privileged-state sequence: reach, grasp, lift, carry, lower, release (success) or
    drop halfway (failure). Positions in metres; arrays (n, d)."""
    t = np.linspace(0.0, 1.0, n)
    obj0 = np.array([0.0, 0.1, 0.02])
    goal = np.array([0.0, -0.1, 0.0])
    tcp0 = np.array([0.0, 0.1, 0.2])
    tcp = np.zeros((n, 3))
    obj = np.tile(obj0, (n, 1))
    grasp = np.zeros(n)
    for i, s in enumerate(t):
        if s < 0.25:  # reach
            tcp[i] = tcp0 + (obj0 - tcp0) * (s / 0.25)
        elif s < 0.45:  # lift
            tcp[i] = obj0 + np.array([0, 0, 0.08]) * ((s - 0.25) / 0.2)
            obj[i], grasp[i] = tcp[i], 1
        elif s < 0.75:  # carry
            a = (s - 0.45) / 0.3
            tcp[i] = obj0 + np.array([0, 0, 0.08]) + (goal + [0, 0, 0.02] - obj0) * np.array([a, a, 0])
            obj[i], grasp[i] = tcp[i], 1
        else:  # lower and release
            a = min(1.0, (s - 0.75) / 0.15)
            tcp[i] = goal + np.array([0, 0, 0.02 + 0.08 * (1 - a)])
            obj[i], grasp[i] = tcp[i], 1.0 if a < 1 else 0.0
    if not success:  # drop at mid-carry: the object falls to the table and stays
        k = int(0.6 * n)
        obj[k:] = obj[k] * [1, 1, 0] + [0, 0, 0.02]
        grasp[k:] = 0
    placed = (np.linalg.norm(obj[:, :2] - goal[:2], axis=1) < 0.04) & (np.abs(obj[:, 2] - 0.02) < 0.005)
    ok = placed & (grasp == 0)
    return {
        "privileged.tcp_pos": tcp,
        "privileged.object_pos": obj,
        "privileged.object_quat": np.tile([1.0, 0, 0, 0], (n, 1)),
        "privileged.other_pos": np.tile([0.1, 0.0, 0.02], (n, 1)),
        "privileged.other_quat": np.tile([1.0, 0, 0, 0], (n, 1)),
        "privileged.goal_pos": np.tile(goal, (n, 1)),
        "privileged.goal_radius": np.full((n, 1), 0.04),
        "privileged.object_rest_z": np.full((n, 1), 0.02),
        "privileged.is_grasped": grasp[:, None],
        "privileged.is_placed": placed[:, None].astype(float),
        "next.success": ok[:, None],
    }


def make_dataset(
    root: Path,
    episodes: list[dict],
    repo_id: str = "test/tiny",
    fps: int = 10,
    image_size: int = 32,
) -> Path:
    """Write a LeRobotDataset v3 at ``root``.

    Each episode dict: ``n`` frames, ``task`` (instruction), optional ``success`` (bool, default True).
    """
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset.create(
        repo_id, fps, features(image_size), root=root, use_videos=True, video_backend="pyav"
    )
    for ep in episodes:
        n = ep["n"]
        states = pick_place_states(n, ep.get("success", True))
        for i in range(n):
            img = np.zeros((image_size, image_size, 3), np.uint8)
            img[..., 0] = frame_value(i)
            img[..., 1] = 40 * (len(ep["task"]) % 6)
            frame = {
                CAMERA: img,
                "observation.state": np.full(9, i, np.float32),
                "action": np.full(7, 0.1 * i, np.float32),
                "task": ep["task"],
            }
            frame |= {k: v[i] if v.dtype == bool else v[i].astype(np.float32) for k, v in states.items()}
            ds.add_frame(frame)
        ds.save_episode()
    ds.finalize()
    return Path(root)


def datasets_override(
    demos: Path,
    rollouts: Path,
    demo_repo: str = "test/demos",
    rollout_repo: str = "test/rollouts",
    names: tuple[str, str] = ("demos", "rollouts"),
) -> str:
    """The Hydra override naming a demo and a rollout fixture dataset (``dataset=lerobot`` layout)."""
    return (
        f"dataset.datasets=[{{name: {names[0]}, repo_id: {demo_repo}, root: '{demos}', source: demo}},"
        f"{{name: {names[1]}, repo_id: {rollout_repo}, root: '{rollouts}', source: rollout}}]"
    )


def compose_config(overrides: list[str]):
    """The project's Hydra config composed in-process (no run directory is created)."""
    from ars.common.config import compose

    return compose(overrides)


def curate_on_fixture(tiny_data, tmp_path, overrides: list[str]):
    """Compose and validate a config over the tiny fixture datasets (horizon 5) and run the curate stage
    into ``tmp_path/run``; returns (config, stage result)."""
    from omegaconf import OmegaConf

    from ars.scoring import stage_curate
    from sim_eval.pipeline import validate

    cfg = compose_config(
        [
            "dataset=lerobot",
            datasets_override(tiny_data["demos"], tiny_data["rollouts"], names=("d", "r")),
            "curation.horizon=5",
            f"paths.data_dir={tmp_path}",
            f"run_dir={tmp_path / 'run'}",
            "progress_bars=false",
            *overrides,
        ]
    )
    OmegaConf.set_struct(cfg, False)
    validate(cfg)
    return cfg, stage_curate.run(cfg, tmp_path / "run")


def save_tiny_model(folder: Path, tasks=(TASK_A, TASK_B), camera: str = CAMERA):
    """A tiny randomly initialised (seeded) progress model of the fixture datasets (camera, 9-d state,
    both tasks) saved at ``folder`` with ``save_pretrained``; returns the model."""
    import torch

    from ars.distill.configuration_progress import ProgressConfig
    from ars.distill.modeling_progress import ProgressRewardModel

    torch.manual_seed(3)
    config = ProgressConfig(
        camera_keys=[camera], state_key="observation.state", state_dim=9, image_size=16, tasks=list(tasks),
        frame_stack=2, ensemble=3, conv_channels=(4, 8), frame_dim=8, state_hidden=8, task_dim=4,
        head_hidden=(16,), device="cpu",
    )  # fmt: skip
    model = ProgressRewardModel(config)
    model.save_pretrained(folder)
    return model
