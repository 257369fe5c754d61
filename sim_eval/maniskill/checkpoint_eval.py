"""Evaluate one checkpoint on a list of initial states in the ArsPickPlace scene, resumable per episode,
and write the result in the layout `sim_eval.aggregate` reads.

States are ``(state id, reset seed)`` pairs: a bank's states (``banks.py``) or evaluation seeds
``eval_seed(seed, i)`` with id i. Each finished episode is written atomically to its own file in the
checkpoint's episode folder (``episode_path``) as it ends, so a killed evaluation resumes at the next
state and never reruns a finished one, whichever worker or machine (``eval.executor=ray``) ran it.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ars.common import atomic
from ars.common.errors import ArsError


class ResultsError(ArsError, ValueError):
    """A results folder holding results made with other settings; nothing is overwritten."""


def episode_path(folder: Path, state: int) -> Path:
    """``<folder>/state_<id>.json``: one finished episode, written atomically (any worker, any machine)."""
    return Path(folder) / f"state_{int(state):06d}.json"


def finished_episodes(folder: Path) -> dict[int, dict]:
    """Episodes already finished for one checkpoint, by state id: the per-episode files in ``folder``, and
    the lines of ``<folder>.jsonl`` that earlier versions appended (a torn last line there is ignored)."""
    folder = Path(folder)
    done: dict[int, dict] = {}
    legacy = folder.with_name(folder.name + ".jsonl")
    if legacy.is_file():
        for line in legacy.read_text().splitlines():
            try:
                e = json.loads(line)
            except json.JSONDecodeError:
                continue
            done[int(e["state"])] = e
    if folder.is_dir():
        for f in folder.glob("state_*.json"):
            e = json.loads(f.read_text())  # written atomically: never torn
            done[int(e["state"])] = e
    return done


@dataclass
class LoadedPolicy:
    """A checkpoint's LeRobot policy with its pre- and postprocessor (``policy_rollout.load_policy``)."""

    path: Path
    policy: Any
    pre: Any
    post: Any

    @classmethod
    def load(cls, pretrained: Path) -> LoadedPolicy:
        from sim_eval.maniskill.policy_rollout import load_policy

        return cls(Path(pretrained), *load_policy(pretrained))


def no_timing() -> dict:
    """The timing of an evaluation that ran nothing (every episode had its file)."""
    return {"seconds": 0.0, "env_steps": 0, "episodes": 0}


def run_states(
    env: Any,
    loaded: LoadedPolicy,
    states: list[tuple[int, int]],
    folder: Path,
    state_key: str,
    env_state_keys: list[str],
    max_steps: int,
    videos: dict[int, Path] | None = None,
    fps: int = 10,
    on_episode: Any = None,
) -> dict:
    """Roll ``loaded`` out from every state of ``states`` without a file in ``folder`` yet, writing each
    episode's file as it ends; returns the timing of this call (seconds, env steps, episodes run).
    ``videos`` maps state ids to the video file to write."""
    from sim_eval.maniskill.heap import freeze_set_up_heap
    from sim_eval.maniskill.policy_rollout import run_episode

    freeze_set_up_heap()  # the scene and the policy are loaded: each scene rebuild now collects cheaply
    done = finished_episodes(folder)
    todo = [(i, s) for i, s in states if i not in done]
    timing = {**no_timing(), "episodes": len(todo)}
    t0 = time.perf_counter()
    for state, seed in todo:
        video = (videos or {}).get(state)
        ok, steps = run_episode(
            env,
            loaded.policy,
            loaded.pre,
            loaded.post,
            seed,
            state_key,
            env_state_keys,
            max_steps,
            video,
            fps,
        )
        e = {"state": state, "seed": seed, "success": bool(ok), "steps": int(steps)}
        e["video"] = str(video) if video else None
        atomic.write_json(episode_path(folder, state), e)
        timing["env_steps"] += int(steps)
        if on_episode is not None:
            on_episode(e)
    timing["seconds"] = round(time.perf_counter() - t0, 3)
    return timing


def collect_episodes(folder: Path, states: list[tuple[int, int]]) -> list[dict]:
    """The finished episodes of ``states``, in state order; KeyError naming the first missing state."""
    done = finished_episodes(folder)
    missing = [i for i, _ in states if i not in done]
    if missing:
        raise KeyError(f"{folder}: no result for state {missing[0]} ({len(missing)} missing)")
    return [done[i] for i, _ in states]


def layout_result(
    method: str, seed: int, step: int, episodes: list[dict], settings: dict, extra: dict
) -> dict[str, Any]:
    """The `sim_eval.aggregate` record: one task (the scene), its success rate, per-state outcomes."""
    n = len(episodes)
    rate = sum(e["success"] for e in episodes) / n if n else 0.0
    return {
        "method": method,
        "seed": int(seed),
        "step": int(step),
        "task_success": {"ArsPickPlace": rate},
        "mean_success": rate,
        "episodes": [
            {"state": e["state"], "success": bool(e["success"]), "steps": e["steps"]} for e in episodes
        ],
        "settings": settings,
        **extra,
    }


def check_results_folder(path: Path, settings: dict) -> bool:
    """True when ``path`` already holds this result (same settings: nothing to do). A result there made
    with other settings is a ResultsError naming what differs."""
    if not path.is_file():
        return False
    try:
        old = json.loads(path.read_text()).get("settings")
    except json.JSONDecodeError:
        return False  # a torn file from a crash is rewritten
    if old != settings:
        keys = sorted(k for k in set(old or {}) | set(settings) if (old or {}).get(k) != settings.get(k))
        raise ResultsError(
            f"{path} holds a result made with other settings (differing: {', '.join(keys)}); results of "
            "different benchmark settings must not mix: set eval.results to another folder or remove it"
        )
    return True


def write_result(path: Path, result: dict) -> Path:
    return atomic.write_json(path, result)
