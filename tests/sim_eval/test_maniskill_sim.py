"""ArsPickPlace-v1 in the simulator: registration, seeding, the expert, and what each fault does.

Episodes run without rendering (``render=False``) except the camera test; one env is shared.
"""

from __future__ import annotations

import numpy as np
import pytest

from sim_eval.maniskill.faults import FaultPlan
from sim_eval.maniskill.rollout import episode_seed, simulate_episode

# ManiSkill 3.0.1 calls np.isnan on torch tensors each step (a NumPy 2 deprecation, harmless here).
pytestmark = [pytest.mark.sim, pytest.mark.filterwarnings("ignore:__array_wrap__:DeprecationWarning")]

# A layout the expert solves (demo 0 of seed 0); the fault tests reuse it so effects are comparable.
SEED = episode_seed(0, "demo", 0)


def _run(env, plan: FaultPlan | None, seed: int = SEED):
    rec, _ = simulate_episode(env, "demo" if plan is None else "rollout", seed, fault_plan=plan, render=False)
    return rec.arrays, rec


def _grasped(a: dict) -> np.ndarray:
    return a["privileged.is_grasped"][:, 0] > 0.5


def _first(mask: np.ndarray) -> int:
    return int(np.argmax(mask)) if mask.any() else -1


def _goal_dist(a: dict) -> np.ndarray:
    return np.linalg.norm(a["privileged.object_pos"][:, :2] - a["privileged.goal_pos"][:, :2], axis=1)


@pytest.fixture(scope="module")
def demo(sim_env):
    return _run(sim_env, None)[0]


def test_env_registers_and_resets_deterministically(sim_env) -> None:
    import gymnasium as gym

    from sim_eval.maniskill.scene import ENV_ID

    assert ENV_ID in gym.registry
    u = sim_env.unwrapped

    def snapshot(seed: int):
        sim_env.reset(seed=seed, options={"reconfigure": True})
        poses = [u.target.pose.raw_pose, u.other.pose.raw_pose, u.agent.tcp.pose.raw_pose]
        return u.episode_config, np.concatenate([p[0].numpy() for p in poses])

    (cfg_a, poses_a), (cfg_b, poses_b), (cfg_c, poses_c) = snapshot(11), snapshot(11), snapshot(12)
    assert cfg_a == cfg_b and np.array_equal(poses_a, poses_b)
    assert cfg_a != cfg_c and not np.allclose(poses_a, poses_c)
    np.testing.assert_allclose(poses_a[:2], cfg_a.target_xy, atol=1e-6)  # placed where the config says
    info = u.evaluate()
    assert {"success", "is_grasped", "is_placed"} <= set(info)
    assert not bool(info["success"][0]) and not bool(info["is_grasped"][0])


def test_main_camera_renders_the_scene(sim_env) -> None:
    from sim_eval.maniskill.recording import render_main

    sim_env.reset(seed=3)
    image = render_main(sim_env)
    assert image.shape == (64, 64, 3) and image.dtype == np.uint8
    assert image.std() > 10  # a scene, not a blank frame


@pytest.mark.parametrize("index", [0, 1])
def test_expert_succeeds(sim_env, index: int) -> None:
    a, rec = _run(sim_env, None, episode_seed(0, "demo", index))
    assert rec.meta.outcome == "success" and rec.meta.faults == ""
    g = _grasped(a)
    assert g.any() and not g[0] and not g[-1]  # grasped in between, released at the end
    assert bool(a["next.success"][-1, 0]) and not bool(a["next.success"][0, 0])
    assert 30 <= rec.num_frames <= 80
    assert np.array_equal(a["action"][-1], np.zeros(7, np.float32))  # the final frame has no action
    np.testing.assert_array_equal(a["observation.state"][:, :3], a["privileged.tcp_pos"])
    assert _goal_dist(a)[-1] <= a["privileged.goal_radius"][-1, 0]


def test_drop_releases_the_object_before_the_goal(sim_env) -> None:
    a, rec = _run(sim_env, FaultPlan(outcome="drop", after_drop="give_up", drop_z=0.12))
    g = _grasped(a)
    released = _first(g[1:] < g[:-1]) + 1  # first 1 -> 0 transition
    assert released > 0
    assert _goal_dist(a)[released] > a["privileged.goal_radius"][0, 0]  # let go away from the goal
    z = a["privileged.object_pos"][:, 2]
    assert z[released - 1] > 0.08 and z[-1] < 0.04  # held high, then it fell to the table
    assert "drop" in rec.meta.faults and rec.meta.outcome == "failure"


def test_drop_with_recovery_regrasps(sim_env) -> None:
    a, rec = _run(sim_env, FaultPlan(outcome="drop", recover=True, drop_z=0.08))
    g = _grasped(a).astype(int)
    assert np.count_nonzero(np.diff(g) == 1) >= 2  # grasped twice
    assert "recovery" in rec.meta.faults.split(",")
    assert rec.meta.outcome == "success"


def test_push_other_moves_the_distractor(sim_env, demo) -> None:
    a, rec = _run(sim_env, FaultPlan(push_other=True, push_dist=0.05))

    def moved(arrays: dict) -> float:
        other = arrays["privileged.other_pos"]
        return float(np.linalg.norm(other[-1, :2] - other[0, :2]))

    assert moved(a) > 0.02 and moved(demo) < 0.005
    assert rec.meta.faults == "push_other"


@pytest.mark.parametrize("variant", ["high", "offset"])
def test_missed_grasp_closes_on_air_then_regrasps(sim_env, variant: str) -> None:
    a, rec = _run(sim_env, FaultPlan(missed_grasp=variant))
    g = _grasped(a)
    first_grasp = _first(g)
    fingers = a["observation.state"][:, 7:9].sum(axis=1)
    closed_empty = (fingers < 0.01) & ~g
    assert first_grasp > 0 and closed_empty[:first_grasp].any()  # fingers shut on nothing first
    assert rec.meta.faults == "missed_grasp,recovery" and rec.meta.outcome == "success"


def test_idle_holds_still(sim_env, demo) -> None:
    a, _ = _run(sim_env, FaultPlan(idle_steps=12, idle_at=0.5))
    step = np.linalg.norm(np.diff(a["privileged.tcp_pos"], axis=0), axis=1)
    still = step < 0.005  # m per 0.1 s frame; moves run at 25-40 mm per frame
    longest = max(len(run) for run in "".join("1" if s else "0" for s in still).split("0"))
    assert longest >= 12
    assert len(a["action"]) >= len(demo["action"]) + 10


def test_wrong_object_attempt_lifts_the_distractor_and_puts_it_back(sim_env) -> None:
    a, rec = _run(sim_env, FaultPlan(wrong_object="grasp"))
    other_z = a["privileged.other_pos"][:, 2]
    first_target_grasp = _first(_grasped(a))
    assert other_z[:first_target_grasp].max() > other_z[0] + 0.02  # the wrong object went up first
    assert abs(other_z[-1] - other_z[0]) < 0.005  # and stands on the table again
    assert rec.meta.faults == "wrong_object_attempt" and rec.meta.outcome == "success"


def test_wrong_object_hover_and_hesitation_dip_without_grasping(sim_env) -> None:
    a, _ = _run(sim_env, FaultPlan(wrong_object="hover"))
    tcp, other = a["privileged.tcp_pos"], a["privileged.other_pos"]
    near_other = (np.linalg.norm(tcp[:, :2] - other[:, :2], axis=1) < 0.015) & (
        tcp[:, 2] < other[:, 2] + 0.08
    )
    assert near_other[: _first(_grasped(a))].any()

    a, _ = _run(sim_env, FaultPlan(hesitation="descend"))
    z = a["privileged.tcp_pos"][: _first(_grasped(a)), 2]
    low = int(np.argmin(z[: len(z) // 2 + 5]))
    assert z[low] > 0.05 and z[low:].max() > z[low] + 0.03  # came down partway, then went back up


def test_misplace_puts_the_object_beside_the_goal(sim_env) -> None:
    a, rec = _run(sim_env, FaultPlan(outcome="misplace", misplace_dist=0.08))
    radius = a["privileged.goal_radius"][0, 0]
    assert _goal_dist(a)[-1] > radius
    assert not _grasped(a)[-1] and a["privileged.object_pos"][-1, 2] < 0.04  # released on the table
    assert rec.meta.outcome == "failure"


def test_give_up_keeps_partial_progress(sim_env, demo) -> None:
    a, rec = _run(sim_env, FaultPlan(outcome="give_up", give_up_stage="mid_transport"))
    assert _grasped(a)[-1]  # still holding the lifted object
    z0 = a["privileged.object_pos"][0, 2]
    assert a["privileged.object_pos"][-1, 2] > z0 + 0.05
    assert _goal_dist(a)[-1] < _goal_dist(a)[0]  # closer to the goal than at the start
    assert len(a["action"]) < len(demo["action"])
    assert rec.meta.outcome == "failure" and rec.meta.faults == "give_up"
