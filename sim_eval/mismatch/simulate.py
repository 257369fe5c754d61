"""Simulate, verify and render one benchmark pair (simulator I/O).

The expert runs state-only, every control step's simulator state and privileged values kept; the steps
that advance the task are selected (``frames.py``) and only those are rendered, by restoring their
states. A pair is rejected (``Rejected`` names why) when the expert fails, when the gripper comes within
``approach_threshold`` (3-D) of the mismatch object at any control step, or when that object moves.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sim_eval.maniskill import success as predicates
from sim_eval.maniskill.appearance import apply_appearance
from sim_eval.maniskill.expert import PlanRunner
from sim_eval.maniskill.features import ACTION_KEY, IMAGE_KEY, SUCCESS_KEY
from sim_eval.maniskill.recording import read_frame_values, render_main
from sim_eval.mismatch.expert_plan import benchmark_plan, verify_tail
from sim_eval.mismatch.frames import advancing_steps, select_frames
from sim_eval.mismatch.pairs import PairSpec

OTHER_STILL = 0.005  # metres: the mismatch object may not move more than this
MAX_ACTIONS = 160

# Per-frame features beyond the demo data's: the mismatch object's view of the task, and timing.
EXTRA_FEATURES: dict[str, tuple[int, ...]] = {
    "privileged.other_rest_z": (1,),
    "privileged.is_other_grasped": (1,),
    "privileged.is_other_placed": (1,),
    "next.other_success": (1,),
    "privileged.control_step": (1,),
}


class Rejected(Exception):
    """The pair's attempt is discarded; the message says why."""


def _extra_values(env: Any, step: int) -> dict[str, np.ndarray]:
    u = env.unwrapped
    info = u.evaluate()
    other = u.other.pose.p[0].cpu().numpy()
    speed = float(np.linalg.norm(u.other.linear_velocity[0].cpu().numpy()))
    rest = u.other_spec.rest_z
    placed = bool(predicates.placed(other, u.goal_pos, u.goal_radius, rest, np.asarray(speed)))
    grasped = bool(info["is_other_grasped"][0])
    f = np.float32
    return {
        "privileged.other_rest_z": np.asarray([rest], f),
        "privileged.is_other_grasped": np.asarray([grasped], f),
        "privileged.is_other_placed": np.asarray([placed], f),
        "next.other_success": np.asarray([placed and not grasped], bool),
        "privileged.control_step": np.asarray([step], f),
    }


def simulate_pair(
    env: Any, spec: PairSpec, frames: int = 32, approach_threshold: float = 0.08
) -> tuple[dict[str, np.ndarray], dict]:
    """Arrays (one row per recorded frame, demo feature names plus ``EXTRA_FEATURES``) and facts
    (control steps, recorded frames, closest approach to the mismatch object in metres)."""
    env.reset(seed=spec.reset_seed, options={"reconfigure": True, "episode_config": spec.episode})
    apply_appearance(env, spec.appearance)
    u = env.unwrapped
    states: list[Any] = []
    values: list[dict[str, np.ndarray]] = []
    closest = [np.inf]

    def watch() -> None:
        tcp = u.agent.tcp.pose.p[0].cpu().numpy()
        closest[0] = min(closest[0], float(np.linalg.norm(tcp - u.other.pose.p[0].cpu().numpy())))

    def capture(action: np.ndarray) -> None:
        """Keep the current state and values with the action about to be applied."""
        watch()
        states.append(u.get_state().clone())
        values.append({**read_frame_values(env), **_extra_values(env, len(states) - 1)})
        values[-1][ACTION_KEY] = np.asarray(action, np.float32)

    def record(action: np.ndarray) -> None:
        capture(action)
        env.step(np.asarray(action, np.float32))

    other_start = u.other.pose.p[0].cpu().numpy().copy()
    PlanRunner(env, record, MAX_ACTIONS).run(benchmark_plan(u.target_spec, u.other_spec))
    capture(np.zeros(7, np.float32))  # the final frame, with a zero action

    def tail(action: np.ndarray) -> None:
        watch()
        env.step(np.asarray(action, np.float32))

    PlanRunner(env, tail, 40).run(verify_tail())
    watch()
    ok = bool(u.evaluate()["success"][0])
    moved = float(np.linalg.norm(u.other.pose.p[0].cpu().numpy() - other_start))
    if not ok:
        raise Rejected("the expert did not place the object")
    if closest[0] < approach_threshold:
        raise Rejected(f"the gripper came within {closest[0]:.3f} m of the mismatch object")
    if moved > OTHER_STILL:
        raise Rejected(f"the mismatch object moved {moved:.3f} m")

    tcp = np.stack([v["privileged.tcp_pos"] for v in values])
    obj = np.stack([v["privileged.object_pos"] for v in values])
    fingers = np.stack([v["observation.state"][-2:] for v in values])
    kept = select_frames(advancing_steps(tcp, fingers, obj), frames)
    images = []
    for k in kept:
        u.set_state(states[k])
        images.append(render_main(env))
    arrays = {key: np.stack([values[k][key] for k in kept]) for key in values[0]}
    arrays[IMAGE_KEY] = np.stack(images)
    facts = {
        "control_steps": len(values),
        "frames": len(kept),
        "closest_approach_m": round(closest[0], 4),
        "final_success": bool(arrays[SUCCESS_KEY][-1, 0]),
    }
    return arrays, facts
