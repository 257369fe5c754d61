"""Scripted expert for ArsPickPlace-v1 on ``control_mode="pd_ee_delta_pose"`` (ManiSkill's IK).

``PlanRunner.run`` executes a plan from ``plan.py`` closed-loop: every control step it reads the TCP and
object poses from the simulator, computes one action with ``ee_control.pose_action`` and hands it
to ``step`` (which records the frame and steps the env). The clean plan is ``plan.expert_plan()``:
approach above the target, descend, close, lift, carry over the goal, lower, open, retreat; moves
across the table happen at ``plan.SAFE_Z`` so the distractor is never touched.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from sim_eval.maniskill import ee_control
from sim_eval.maniskill.plan import (
    MIN_TCP_Z,
    Grip,
    Idle,
    Move,
    Segment,
    Stop,
    Wait,
    expert_plan,
    place_height,
)

StepFn = Callable[[np.ndarray], "dict | None"]  # may return the step's info (evaluate() after it)
MAX_ACTIONS = 180  # hard cap per episode (the env's time limit is 200)


def _np(t: Any) -> np.ndarray:
    """A torch tensor or array as float64 numpy."""
    return np.asarray(t.cpu().numpy() if hasattr(t, "cpu") else t, dtype=np.float64)


@dataclass
class SceneState:
    """Simulator state the expert needs, as numpy (positions m, quaternions wxyz, world frame)."""

    tcp_pos: np.ndarray
    tcp_quat: np.ndarray
    gripper_qpos: np.ndarray  # (2,) finger joint positions, m
    target_pos: np.ndarray
    target_quat: np.ndarray
    other_pos: np.ndarray
    other_quat: np.ndarray
    goal_pos: np.ndarray
    is_grasped: bool

    @classmethod
    def read(cls, env: gym.Env, info: dict | None = None) -> SceneState:
        """The scene now; ``info`` is ``evaluate()`` of this very state when the caller has it (then the
        grasp is read from it rather than queried from the contacts again)."""
        u = env.unwrapped
        tcp = _np(u.agent.tcp.pose.raw_pose)[0]
        tgt = _np(u.target.pose.raw_pose)[0]
        oth = _np(u.other.pose.raw_pose)[0]
        return cls(
            tcp_pos=tcp[:3],
            tcp_quat=tcp[3:],
            gripper_qpos=_np(u.agent.robot.get_qpos())[0, -2:],
            target_pos=tgt[:3],
            target_quat=tgt[3:],
            other_pos=oth[:3],
            other_quat=oth[3:],
            goal_pos=np.asarray(u.goal_pos, dtype=np.float64),
            is_grasped=bool((u.agent.is_grasping(u.target) if info is None else info["is_grasped"])[0]),
        )


class PlanRunner:
    """Executes plan segments in an env, one ``step(action)`` call per control step."""

    def __init__(
        self, env: gym.Env, step: StepFn, max_actions: int = MAX_ACTIONS, info: dict | None = None
    ) -> None:
        """``info``: what the reset returned for the start state, if at hand (see :meth:`SceneState.read`)."""
        self.env = env
        self.step_fn = step
        self._info = info  # evaluate() of the current state, or None: not known
        self.max_actions = max_actions
        self.n_actions = 0
        self.gripper = ee_control.GRIPPER_OPEN
        self.label = ""  # the label of the segment being executed (recorded per frame by the caller)
        u = env.unwrapped
        self._target_spec = u.target_spec
        self._other_spec = u.other_spec

    @property
    def exhausted(self) -> bool:
        return self.n_actions >= self.max_actions

    def _act(self, action: np.ndarray) -> None:
        self._info = self.step_fn(action)
        self.n_actions += 1

    def _read(self) -> SceneState:
        return SceneState.read(self.env, self._info)

    def _hold_action(self, s: SceneState, hold_pos: np.ndarray, yaw: float) -> np.ndarray:
        return ee_control.pose_action(s.tcp_pos, s.tcp_quat, hold_pos, yaw, self.gripper)

    def run(self, plan: list[Segment]) -> None:
        for seg in plan:
            if self.exhausted or isinstance(seg, Stop):
                return
            self.label = seg.label
            if isinstance(seg, Move):
                self._move(seg)
            else:
                self._hold(seg)

    def _hold(self, seg: Grip | Idle | Wait) -> None:
        s = self._read()
        hold_pos, yaw = s.tcp_pos.copy(), ee_control.gripper_yaw(s.tcp_quat)
        if isinstance(seg, Grip):
            self.gripper = seg.gripper
        steps = max(0, seg.until - self.n_actions) if isinstance(seg, Wait) else seg.steps
        for _ in range(steps):
            if self.exhausted:
                return
            self._act(self._hold_action(s, hold_pos, yaw))
            s = self._read()

    def _yaw_for(self, seg: Move, s: SceneState) -> float:
        current = ee_control.gripper_yaw(s.tcp_quat)
        if seg.yaw == "target":
            obj_yaw = ee_control.object_yaw(s.target_quat)
            return ee_control.grasp_yaw(obj_yaw, self._target_spec.yaw_period, current)
        if seg.yaw == "other":
            obj_yaw = ee_control.object_yaw(s.other_quat)
            return ee_control.grasp_yaw(obj_yaw, self._other_spec.yaw_period, current)
        return current

    def _goal_point(self, seg: Move, s: SceneState, start_pos: np.ndarray, yaw: float) -> np.ndarray:
        """Where the TCP should go this step (m, world)."""
        anchors = {"target": s.target_pos, "other": s.other_pos, "goal": s.goal_pos, "start": start_pos}
        anchor = anchors.get(seg.anchor, np.zeros(3))
        offset = np.asarray(seg.offset, dtype=np.float64)
        if seg.offset_frame == "gripper":
            c, s_ = np.cos(yaw), np.sin(yaw)
            offset = np.array([c * offset[0] - s_ * offset[1], s_ * offset[0] + c * offset[1], offset[2]])
        point = anchor + offset
        if seg.z == "place":
            point[2] = place_height(self._target_spec.rest_z)
        elif seg.z is not None:
            point[2] = seg.z
        if seg.carry and s.is_grasped:
            # The point is meant for the target's centre: keep the TCP's current offset from it.
            point = point + (s.tcp_pos - s.target_pos)
        point[2] = max(point[2], MIN_TCP_Z)
        return point

    def _move(self, seg: Move) -> None:
        self.gripper = seg.gripper
        s = self._read()
        start_pos = s.tcp_pos.copy()
        yaw = self._yaw_for(seg, s)
        for _ in range(seg.max_steps):
            point = self._goal_point(seg, s, start_pos, yaw)
            if ee_control.at_position(s.tcp_pos, point, seg.tol) or self.exhausted:
                return
            self._act(ee_control.pose_action(s.tcp_pos, s.tcp_quat, point, yaw, self.gripper, seg.speed))
            s = self._read()


def run_expert(
    env: gym.Env, step: StepFn, plan: list[Segment] | None = None, max_actions: int = MAX_ACTIONS
) -> int:
    """Run ``plan`` (default: the clean expert plan) from the env's current state; returns #actions."""
    runner = PlanRunner(env, step, max_actions)
    runner.run(expert_plan() if plan is None else plan)
    return runner.n_actions
