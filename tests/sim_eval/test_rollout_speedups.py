"""The evaluation and data-generation shortcuts of issue 29 change no result: grasp flags from one contact
pass equal ManiSkill's ``is_grasping``, a rebuilt scene's reused render materials start as new ones, the
rollout loop that skips building observations between MLP chunks sends the same actions, and the heap is
frozen once per process."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from sim_eval.maniskill.rollout import episode_seed, simulate_episode

pytestmark = [pytest.mark.sim, pytest.mark.filterwarnings("ignore:__array_wrap__:DeprecationWarning")]

ENV_KEYS = ["privileged.object_pos - privileged.tcp_pos", "privileged.goal_pos - privileged.tcp_pos"]


def test_grasp_flags_equal_is_grasping_at_every_step_of_an_expert_episode(sim_env):
    from sim_eval.maniskill.grasp import grasp_flags

    u = sim_env.unwrapped
    seen = []
    original = sim_env.step

    def step(action):
        out = original(action)
        fast = grasp_flags(u.agent, u.scene, [u.target, u.other])
        slow = [u.agent.is_grasping(u.target), u.agent.is_grasping(u.other)]
        for f, s in zip(fast, slow, strict=True):
            assert f.dtype == s.dtype and f.shape == s.shape and bool((f == s).all())
        assert bool(out[4]["is_grasped"][0]) == bool(slow[0][0])  # evaluate() uses them
        seen.append(bool(slow[0][0]))
        return out

    sim_env.step = step
    try:
        simulate_episode(sim_env, "demo", episode_seed(0, "demo", 0), render=False)
    finally:
        del sim_env.step
    assert any(seen) and not all(seen)  # the episode grasps and releases: both branches compared


def test_a_rebuilt_scene_reuses_its_materials_reset_to_their_first_colour(sim_env):
    import sapien.render

    u = sim_env.unwrapped

    def colours():
        out = {}
        for key, actor in u._shape_actors.items():
            body = actor._objs[0].find_component_by_type(sapien.render.RenderBodyComponent)
            out[key] = (body.render_shapes[0].material, tuple(body.render_shapes[0].material.base_color))
        return out

    sim_env.reset(seed=5, options={"reconfigure": True})
    first = colours()
    sim_env.reset(seed=6, options={"reconfigure": True})
    second = colours()
    cfg = u.episode_config
    coloured = {(cfg.target_shape, 0), (cfg.other_shape, 1)}
    for key, (material, rgba) in second.items():
        assert material is first[key][0]  # made once per env, not per rebuild
        if key not in coloured:  # parked actors: white, as a new material is, whatever the last episode did
            assert rgba == pytest.approx((1.0, 1.0, 1.0, 1.0))


def _policy(sim_env):
    from policy.build import build_policy
    from sim_eval.maniskill.recording import read_frame_values

    sim_env.reset(seed=1, options={"reconfigure": True})
    from policy import env_state

    v = read_frame_values(sim_env)
    dims = {"observation.state": v["observation.state"].shape[0]}
    dims["observation.environment_state"] = env_state.compose(v, env_state.parse(ENV_KEYS)).shape[0]
    dims["action"] = 7

    def stats(n):
        return {
            "mean": np.zeros(n, np.float32),
            "std": np.ones(n, np.float32) * 0.5,
            "min": -np.ones(n, np.float32),
            "max": np.ones(n, np.float32),
        }

    torch.manual_seed(0)
    built = build_policy(
        "mlp_chunk",
        10,
        dims,
        {k: stats(n) for k, n in dims.items()},
        {"hidden_dims": [16], "n_action_steps": 5},
    )
    return built


class _Opaque:
    """The same policy without ``needs_observation``: the loop builds every step's observation."""

    def __init__(self, policy):
        self._p = policy
        self.config = policy.config

    def reset(self):
        self._p.reset()

    def select_action(self, batch):
        return self._p.select_action(batch)


def test_skipping_observations_between_chunks_sends_the_same_actions(sim_env):
    from sim_eval.maniskill.policy_rollout import run_episode

    built = _policy(sim_env)
    runs = {}
    for name, policy in (("fast", built.policy), ("every step", _Opaque(built.policy))):
        actions, calls = [], [0]
        original = sim_env.step

        def pre(batch, calls=calls):
            calls[0] += 1
            return built.preprocessor(batch)

        def step(action, actions=actions, original=original):
            actions.append(np.array(action))
            return original(action)

        sim_env.step = step
        try:
            result = run_episode(
                sim_env, policy, pre, built.postprocessor, 77, "observation.state", ENV_KEYS, 23
            )
        finally:
            del sim_env.step
        runs[name] = (result, np.stack(actions), calls[0])
    (r_fast, a_fast, n_fast), (r_all, a_all, n_all) = runs["fast"], runs["every step"]
    assert r_fast == r_all and np.array_equal(a_fast, a_all) and len(a_fast) == 23
    assert n_all == 23 and n_fast == 5  # a chunk of 5 actions per observation


def test_the_heap_is_frozen_once_per_process(monkeypatch):
    import gc

    from sim_eval.maniskill import heap

    calls = []
    monkeypatch.setattr(heap, "_frozen", False)
    monkeypatch.setattr(gc, "freeze", lambda: calls.append("freeze"))
    assert heap.freeze_set_up_heap() is True
    assert heap.freeze_set_up_heap() is False
    assert calls == ["freeze"]
