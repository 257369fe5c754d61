"""ManiSkill evaluation on Ray actors (``eval.executor=ray``): blocks of initial states, a pool of workers.

The unit of work is a ``StatesBlock``: one checkpoint, a run of consecutive states of the evaluation
states (a bank's or the evaluation seeds'). ``SceneActor`` is a Ray actor that builds the ArsPickPlace
scene once (SAPIEN's start-up and shader warm-up are paid once per actor, not per checkpoint), keeps the
last checkpoint it loaded, and runs each state through the same ``checkpoint_eval.run_states`` as the
local evaluation: every episode's file is written atomically as it ends and states that already have one
are skipped, so a block Ray retries after a lost actor (``ray.max_restarts``) runs only the episode that
was in flight. The run directory must be on a filesystem every node sees.

The driver side is ``sim_eval.ray_pool.RayEvaluator(ray_cfg, SceneActor)``; ``evaluate_all`` runs every
pending checkpoint's blocks on one pool at once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim_eval.ray_pool import CheckpointsFailed, RayEvaluator, answer_block

DEFAULT_BLOCK = 5  # states per block: a 50-state bank spreads over 10 actors


@dataclass(frozen=True)
class StatesBlock:
    """States ``states`` (``(state id, reset seed)``, consecutive) of checkpoint ``pretrained``, each
    episode's file into ``folder``; ``videos`` pairs state ids with the video file to write."""

    key: str  # the checkpoint evaluation it belongs to (its episode folder)
    pretrained: str
    states: tuple[tuple[int, int], ...]
    folder: str
    image_size: int
    state_key: str
    env_state_keys: tuple[str, ...]
    max_steps: int
    videos: tuple[tuple[int, str], ...] = ()
    fps: int = 10

    def label(self) -> str:
        return f"checkpoint {self.pretrained}, states {self.states[0][0]}..{self.states[-1][0]}"


def blocks_of(key: str, states: list[tuple[int, int]], size: int, **fields: Any) -> list[StatesBlock]:
    """``states`` cut into blocks of at most ``size`` consecutive states, in order (pure); ``fields`` are
    the other ``StatesBlock`` fields (the same for every block of a checkpoint)."""
    if size < 1:
        raise ValueError(f"block={size}: give at least 1 state per block")
    videos = dict(fields.pop("videos", ()))
    out = []
    for k in range(0, len(states), size):
        run = tuple(states[k : k + size])
        mine = tuple((i, videos[i]) for i, _ in run if i in videos)
        out.append(StatesBlock(key, states=run, videos=mine, **fields))
    return out


class SceneActor:
    """One ManiSkill evaluation worker (a Ray actor): one scene, the last checkpoint loaded."""

    def __init__(self, threads: int = 1) -> None:
        import torch

        torch.set_num_threads(max(1, int(threads)))
        self._env: Any = None
        self._image_size: int | None = None
        self._loaded: Any = None

    def run_block(self, block: StatesBlock) -> dict[str, Any]:
        """``{"key", "n", "worker", "timing"}`` once every state of the block has its episode file, or
        ``{"key", "n", "worker", "error"}`` when the checkpoint does not load here or an episode fails
        (the block's finished episodes keep their files)."""
        from sim_eval.maniskill.checkpoint_eval import LoadedPolicy, run_states

        def load() -> None:
            if self._env is None or self._image_size != block.image_size:
                from sim_eval.maniskill.scene import make_env

                if self._env is not None:
                    self._env.close()
                self._env, self._image_size = make_env(block.image_size), block.image_size
            if self._loaded is None or str(self._loaded.path) != block.pretrained:
                self._loaded = None
                self._loaded = LoadedPolicy.load(Path(block.pretrained))

        def run() -> dict:
            videos = {i: Path(v) for i, v in block.videos}
            timing = run_states(
                self._env,
                self._loaded,
                list(block.states),
                Path(block.folder),
                block.state_key,
                list(block.env_state_keys),
                block.max_steps,
                videos,
                block.fps,
            )
            return {"timing": timing}

        return answer_block(block.key, len(block.states), block.pretrained, block.label(), load, run)


class BlockTally:
    """The driver's bookkeeping of block answers, whoever ran them (Ray actors or local processes):
    the first failure of each key, the summed timing of each key's blocks, ``on_block(answer)`` for every
    answer and ``on_checkpoint(key, timing)`` once the last block of a key without failures is in."""

    def __init__(
        self,
        blocks: list[StatesBlock],
        on_block: Callable[[dict], Any] | None = None,
        on_checkpoint: Callable[[str, dict], Any] | None = None,
    ) -> None:
        self.left: dict[str, int] = {}
        for b in blocks:
            self.left[b.key] = self.left.get(b.key, 0) + 1
        self.timing: dict[str, dict] = {}
        self.errors: dict[str, str] = {}
        self.on_block, self.on_checkpoint = on_block, on_checkpoint

    def take(self, answer: dict) -> None:
        from sim_eval.maniskill.checkpoint_eval import no_timing

        k = answer["key"]
        self.left[k] -= 1
        if "error" in answer:
            self.errors.setdefault(k, f"{answer['error']} (worker {answer['worker']})")
        else:
            t = self.timing.setdefault(k, no_timing())
            for name in t:
                t[name] += answer["timing"][name]
        if self.on_block is not None:
            self.on_block(answer)
        if self.left[k] == 0 and k not in self.errors and self.on_checkpoint is not None:
            t = self.timing[k]
            self.on_checkpoint(k, {**t, "seconds": round(t["seconds"], 3)})


def evaluate_all(
    ray_cfg: Any,
    blocks: list[StatesBlock],
    on_block: Callable[[dict], Any] | None = None,
    on_checkpoint: Callable[[str, dict], Any] | None = None,
) -> dict[str, str]:
    """Run ``blocks`` on a new pool of ``SceneActor``; returns the first failure (with its worker) of each
    key that had a failed block. ``on_block`` gets every block's answer as it comes in (a progress bar);
    ``on_checkpoint(key, timing)`` is called when the last block of a key without failures is in, with
    the summed timing of its blocks (seconds are actor seconds)."""
    tally = BlockTally(blocks, on_block, on_checkpoint)
    with RayEvaluator(ray_cfg, SceneActor) as evaluator:
        for b in blocks:
            evaluator.submit(b)
        while evaluator.in_flight:
            answer = evaluator.next_done()
            if answer is not None:
                tally.take(answer)
    return tally.errors


def failed(errors: dict[str, str], total: int) -> CheckpointsFailed:
    """The error for checkpoints ``errors`` names (the other ``total - len(errors)`` have results)."""
    names = "; ".join(f"{k}: {v}" for k, v in errors.items())
    return CheckpointsFailed(
        f"{len(errors)} of {total} checkpoint(s) could not be evaluated: {names}. The others have their "
        "results; fix the cause and rerun (finished episodes are kept)"
    )
