"""Simulate and record one demo (clean expert) or rollout (fault-injected) episode."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np

from sim_eval.maniskill.episode_config import EpisodeConfig
from sim_eval.maniskill.episode_record import EpisodeMeta, EpisodeRecord
from sim_eval.maniskill.expert import MAX_ACTIONS, PlanRunner
from sim_eval.maniskill.faults import FaultPlan, rollout_plan, sample_fault_plan
from sim_eval.maniskill.plan import Segment, expert_plan
from sim_eval.maniskill.recording import EpisodeRecorder

SOURCES = ("demo", "rollout")
SEGMENT_KEY = "segment"  # per-frame plan segment label (str); not a dataset feature
_SOURCE_CODE = {"demo": 1, "rollout": 2}


def episode_seed(seed: int, source: str, index: int) -> int:
    """Reset seed of episode ``index`` of ``source``, a pure function of (seed, source, index)."""
    if source not in _SOURCE_CODE:
        raise ValueError(f"source {source!r} is not one of {SOURCES}")
    state = np.random.SeedSequence([int(seed), _SOURCE_CODE[source], int(index)]).generate_state(1)
    return int(state[0] & 0x7FFFFFFF)


def fault_plan_for(ep_seed: int) -> FaultPlan:
    """The fault plan of a rollout, drawn from its own stream of the episode seed."""
    return sample_fault_plan(np.random.default_rng([ep_seed, 0xFA17]))


def simulate_episode(
    env: gym.Env,
    source: str,
    ep_seed: int,
    fault_plan: FaultPlan | None = None,
    render: bool = True,
    max_actions: int = MAX_ACTIONS,
) -> tuple[EpisodeRecord, dict[str, float]]:
    """Reset ``env`` (from ``scene.make_env``) to ``ep_seed``, run the expert (demo) or a faulty
    plan (rollout) and record every frame.

    A rollout's fault plan defaults to ``fault_plan_for(ep_seed)``. Returns the record and the
    seconds spent rendering and simulating.
    """
    if source not in SOURCES:
        raise ValueError(f"source {source!r} is not one of {SOURCES}")
    if source == "demo":
        return simulate_plan(env, source, ep_seed, lambda cfg: expert_plan(), "", render, max_actions)
    fault_plan = fault_plan_for(ep_seed) if fault_plan is None else fault_plan
    return simulate_plan(
        env,
        source,
        ep_seed,
        lambda cfg: rollout_plan(cfg, fault_plan),
        ",".join(fault_plan.names),
        render,
        max_actions,
    )


def simulate_plan(
    env: gym.Env,
    source: str,
    ep_seed: int,
    make_plan: Callable[[EpisodeConfig], list[Segment]],
    faults: str,
    render: bool = True,
    max_actions: int = MAX_ACTIONS,
) -> tuple[EpisodeRecord, dict[str, float]]:
    """Reset to ``ep_seed``, run ``make_plan(episode_config)`` and record every frame, plus the label of
    the segment each frame's action came from (array ``segment``, "end" on the final frame). Without
    ``render`` the camera is never touched and the image array is a (T+1, 1, 1, 3) placeholder."""
    # Rebuilding the scene costs ~0.15 s and makes an episode bit-identical whatever ran before it
    # (PhysX keeps solver state across plain resets).
    _, info = env.reset(seed=ep_seed, options={"reconfigure": True})
    cfg = env.unwrapped.episode_config
    recorder = EpisodeRecorder(env, render=render, info=info)
    labels: list[str] = []
    runner: PlanRunner | None = None

    def step(action: np.ndarray) -> dict:
        labels.append(runner.label)
        return recorder.step(action)

    runner = PlanRunner(env, step, max_actions, info=info)
    runner.run(make_plan(cfg))
    arrays = recorder.finish()
    arrays[SEGMENT_KEY] = np.asarray([*labels, "end"])
    if not render:  # keep the record well-formed: a placeholder the writer knows to leave out
        arrays["observation.images.main"] = np.zeros((len(arrays["action"]), 1, 1, 3), dtype=np.uint8)
    meta = EpisodeMeta(
        source=source,
        seed=int(ep_seed),
        instruction=cfg.instruction,
        target_object=cfg.target_name,
        other_object=cfg.other_name,
        faults=faults,
        outcome="success" if bool(arrays["next.success"][-1, 0]) else "failure",
    )
    return EpisodeRecord(arrays=arrays, meta=meta), recorder.timings
