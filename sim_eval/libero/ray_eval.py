"""LIBERO evaluation on Ray actors (``executor=ray``): blocks of rollouts, a pool of workers, any machine.

The unit of work is a ``Block``: one checkpoint, one task, a range of consecutive rollout indices.
``EvalActor`` is a Ray actor that loads a checkpoint once (it keeps the last one, so a pool that moves on
to the next checkpoint reloads once per actor) and runs each rollout of a block through the same code
as the local workers (``sim_eval.libero.evaluate.run_block``: LeRobot's ``LiberoEnv`` and ``rollout``,
one env for the block's consecutive rollouts), writing each rollout's result file atomically as it
finishes. Before running a block it looks for those files, so a block that Ray runs again (its actor
was killed: ``ray.max_restarts`` restarts the actor and retries the task) only runs the rollouts that
were in flight; a finished rollout never runs twice, whichever machine ran it. The results folder must
be on a filesystem every node sees.

The driver side is ``sim_eval.ray_pool.RayEvaluator(ray_cfg, EvalActor)``, shared with the ManiSkill
evaluator. A block that cannot run (the checkpoint fails to load on a worker, a rollout raises) comes back
as a failure naming the checkpoint, the block and the worker, so the other checkpoints still get
evaluated.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ars.common.config import ConfigError
from sim_eval.libero.evaluate import Job, consecutive
from sim_eval.libero.settings import DEFAULT_BLOCK
from sim_eval.ray_pool import CheckpointsFailed, EvalLost, RayEvalError, RayEvaluator, answer_block


@dataclass(frozen=True)
class Block:
    """Rollouts ``jobs`` (one task, consecutive indices) of one checkpoint, results into ``work``.

    ``initargs`` are ``sim_eval.libero.evaluate._init``'s arguments (checkpoint, suite, image size, step
    cap, videos, work folder; ``LiberoSettings.initargs``): an actor reloads only when they change.
    """

    key: str  # what the block belongs to (the caller's name for its checkpoint evaluation)
    initargs: tuple
    jobs: tuple[Job, ...]

    @property
    def checkpoint(self) -> str:
        return str(self.initargs[0])

    @property
    def work(self) -> Path:
        return Path(self.initargs[5])

    def label(self) -> str:
        j = self.jobs
        return f"checkpoint {self.checkpoint}, task {j[0].task_id}, rollouts {j[0].index}..{j[-1].index}"


def blocks_of(key: str, initargs: tuple, jobs: list[Job], size: int = DEFAULT_BLOCK) -> list[Block]:
    """``jobs`` cut into blocks of at most ``size`` consecutive rollouts of one task, in order (pure)."""
    if size < 1:
        raise ConfigError(f"block={size}: give at least 1 rollout per block")
    return [Block(key, initargs, tuple(run)) for run in consecutive(jobs, size)]


class EvalActor:
    """One evaluation worker (a Ray actor): loads a checkpoint once, runs many rollouts."""

    def __init__(self, threads: int = 1) -> None:
        self._loaded: tuple | None = None
        self.threads = threads  # the CPUs Ray gave this actor (torch and llvmpipe threads)

    def run_block(self, block: Block) -> dict[str, Any]:
        """``{"key", "n", "worker", "results": [rollout results]}``, or ``{"key", "n", "worker", "error"}``
        when the checkpoint cannot be loaded here or a rollout fails (its finished rollouts are kept);
        ``n`` is the block's number of rollouts."""

        def load() -> None:
            from sim_eval.libero import evaluate  # a node without LIBERO or lerobot fails here, named

            if self._loaded != block.initargs:
                self._loaded = None
                evaluate._init(*block.initargs, threads=self.threads)
                self._loaded = block.initargs

        def run() -> dict:
            from sim_eval.libero import evaluate

            return {"results": evaluate.run_block(list(block.jobs), skip_finished=True)}

        return answer_block(block.key, len(block.jobs), block.checkpoint, block.label(), load, run)


__all__ = [
    "DEFAULT_BLOCK",
    "Block",
    "CheckpointsFailed",
    "EvalActor",
    "EvalLost",
    "RayEvalError",
    "RayEvaluator",
    "blocks_of",
]
