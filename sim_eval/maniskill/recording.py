"""Frame-by-frame recording of an ArsPickPlace episode (simulator I/O).

``EpisodeRecorder.step(action)`` captures frame k (image, state, privileged values, success) and
then applies action k; ``finish()`` captures the final frame with a zero action. Only recorded
frames are rendered: the env runs with ``obs_mode="state"`` and the ``main`` camera is rendered
explicitly here.
"""

from __future__ import annotations

import time
from collections import defaultdict
from typing import Any

import gymnasium as gym
import numpy as np

from sim_eval.maniskill.features import ACTION_KEY, IMAGE_KEY, STATE_KEY, SUCCESS_KEY

CAMERA = "main"


def render_main(env: gym.Env) -> np.ndarray:
    """(H, W, 3) uint8 RGB image of the ``main`` camera in the current state."""
    u = env.unwrapped
    u.scene.update_render(update_sensors=True, update_human_render_cameras=False)
    cam = u.scene.sensors[CAMERA]
    cam.capture()
    rgb = cam.get_obs(rgb=True, depth=False, position=False, segmentation=False)["rgb"]
    return np.ascontiguousarray(rgb[0].cpu().numpy().astype(np.uint8))


def _row(t: Any) -> np.ndarray:
    """Row 0 of a (1, n) torch tensor as float32 numpy."""
    return t[0].detach().cpu().numpy().astype(np.float32)


def _f32(value: float) -> np.ndarray:
    return np.asarray([value], dtype=np.float32)


def read_frame_values(env: gym.Env, info: dict | None = None) -> dict[str, np.ndarray]:
    """State, privileged values and success of the current state, keyed by feature name.

    ``info`` is the ``evaluate()`` result of this very state when the caller has it (the info dict that
    ``env.reset`` and ``env.step`` return, computed after the step): evaluating is the costliest read
    (four contact-impulse queries), and it is deterministic in the state, so it is not run twice."""
    u = env.unwrapped
    if info is None:
        info = u.evaluate()
    tcp = _row(u.agent.tcp.pose.raw_pose)
    target = _row(u.target.pose.raw_pose)
    other = _row(u.other.pose.raw_pose)
    fingers = _row(u.agent.robot.get_qpos())[-2:]
    return {
        STATE_KEY: np.concatenate([tcp[:3], tcp[3:7], fingers]).astype(np.float32),
        "privileged.tcp_pos": tcp[:3],
        "privileged.object_pos": target[:3],
        "privileged.object_quat": target[3:7],
        "privileged.other_pos": other[:3],
        "privileged.other_quat": other[3:7],
        "privileged.goal_pos": np.asarray(u.goal_pos, dtype=np.float32),
        "privileged.goal_radius": _f32(u.goal_radius),
        "privileged.object_rest_z": _f32(u.target_rest_z),
        "privileged.is_grasped": _f32(float(info["is_grasped"][0])),
        "privileged.is_placed": _f32(float(info["is_placed"][0])),
        SUCCESS_KEY: np.asarray([bool(info["success"][0])], dtype=bool),
    }


class EpisodeRecorder:
    """Collects frames 0..T of one episode; ``timings`` holds seconds spent rendering and simulating."""

    def __init__(self, env: gym.Env, render: bool = True, info: dict | None = None) -> None:
        """``info``: what ``env.reset`` returned for the state the episode starts in (else evaluated)."""
        self.env = env
        self.render = render
        self._info = info  # evaluate() of the current state, from the reset or the last step
        self.columns: dict[str, list[np.ndarray]] = defaultdict(list)
        self.timings = {"render": 0.0, "simulate": 0.0}

    def _capture(self, action: np.ndarray) -> None:
        t0 = time.perf_counter()
        if self.render:
            self.columns[IMAGE_KEY].append(render_main(self.env))
        t1 = time.perf_counter()
        for key, value in read_frame_values(self.env, self._info).items():
            self.columns[key].append(value)
        self.columns[ACTION_KEY].append(np.asarray(action, dtype=np.float32))
        self.timings["render"] += t1 - t0
        self.timings["simulate"] += time.perf_counter() - t1

    def step(self, action: np.ndarray) -> dict:
        """Record the current frame with ``action``, then apply it; returns the step's info (evaluate() of
        the state it reached)."""
        self._capture(action)
        t0 = time.perf_counter()
        self._info = self.env.step(np.asarray(action, dtype=np.float32))[4]
        self.timings["simulate"] += time.perf_counter() - t0
        return self._info

    def finish(self) -> dict[str, np.ndarray]:
        """Record the final frame (zero action) and return the stacked columns."""
        self._capture(np.zeros(7, dtype=np.float32))
        return {k: np.stack(v) for k, v in self.columns.items()}
