"""Evaluate one checkpoint on a list of initial states in the ArsPickPlace scene, resumable per episode,
and write the result in the layout `sim_eval.aggregate` reads.

States are ``(state id, reset seed)`` pairs: a bank's states (``banks.py``) or evaluation seeds
``eval_seed(seed, i)`` with id i. Each finished episode is appended to ``<folder>/<step>.jsonl`` as it
ends, so a killed evaluation resumes at the next state and never reruns a finished one.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from ars.common import atomic


class ResultsError(ValueError):
    """A results folder holding results made with other settings; nothing is overwritten."""


def finished_episodes(path: Path) -> dict[int, dict]:
    """Episodes already in a per-checkpoint JSON-lines file, by state id (a torn last line is ignored)."""
    done: dict[int, dict] = {}
    if not path.is_file():
        return done
    for line in path.read_text().splitlines():
        try:
            e = json.loads(line)
        except json.JSONDecodeError:
            continue
        done[int(e["state"])] = e
    return done


def evaluate_states(
    env: Any,
    pretrained: Path,
    states: list[tuple[int, int]],
    journal: Path,
    state_key: str,
    env_state_keys: list[str],
    max_steps: int,
    videos: dict[int, Path] | None = None,
    fps: int = 10,
    on_episode: Any = None,
) -> tuple[list[dict], dict]:
    """Roll the checkpoint out from every state not in ``journal`` yet; returns (episodes in state order,
    timing of this call: seconds and env steps). ``videos`` maps state ids to the video file to write."""
    from sim_eval.maniskill.policy_rollout import load_policy, run_episode

    done = finished_episodes(journal)
    todo = [(i, s) for i, s in states if i not in done]
    timing = {"seconds": 0.0, "env_steps": 0, "episodes": len(todo)}
    if todo:
        policy, pre, post = load_policy(pretrained)
        journal.parent.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        with open(journal, "a") as f:
            for state, seed in todo:
                video = (videos or {}).get(state)
                ok, steps = run_episode(
                    env, policy, pre, post, seed, state_key, env_state_keys, max_steps, video, fps
                )
                e = {"state": state, "seed": seed, "success": bool(ok), "steps": int(steps)}
                e["video"] = str(video) if video else None
                f.write(json.dumps(e) + "\n")
                f.flush()
                done[state] = e
                timing["env_steps"] += int(steps)
                if on_episode is not None:
                    on_episode(e)
        timing["seconds"] = round(time.perf_counter() - t0, 3)
    return [done[i] for i, _ in states], timing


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
