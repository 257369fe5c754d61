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

``RayEvaluator`` is the driver side: a ``ray.util.ActorPool`` of ``ray.eval.actors`` actors, each asking
``ray.eval.num_cpus`` CPUs and ``ray.eval.num_gpus`` GPUs; blocks go in with ``submit`` (at any time: the
watcher adds checkpoints as training writes them) and come out finished with ``next_done``. A block that
cannot run (the checkpoint fails to load on a worker, a rollout raises) comes back as a failure naming
the checkpoint, the block and the worker, so the other checkpoints still get evaluated.
"""

from __future__ import annotations

import os
import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim_eval.libero.evaluate import Job, consecutive

DEFAULT_BLOCK = 10  # rollouts per block: short enough to spread a 10-task x 100 evaluation over many actors


@dataclass(frozen=True)
class Block:
    """Rollouts ``jobs`` (one task, consecutive indices) of one checkpoint, results into ``work``.

    ``initargs`` are ``sim_eval.libero.evaluate._init``'s arguments (checkpoint, suite, image size, step
    cap, videos, work folder): an actor reloads only when they change.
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
        raise ValueError(f"block={size}: give at least 1 rollout per block")
    return [Block(key, initargs, tuple(run)) for run in consecutive(jobs, size)]


def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


class EvalActor:
    """One evaluation worker (a Ray actor): loads a checkpoint once, runs many rollouts."""

    def __init__(self, threads: int = 1) -> None:
        self._loaded: tuple | None = None
        self.threads = threads  # the CPUs Ray gave this actor (torch and llvmpipe threads)

    def run_block(self, block: Block) -> dict[str, Any]:
        """``{"key", "n", "worker", "results": [rollout results]}``, or ``{"key", "n", "worker", "error"}``
        when the checkpoint cannot be loaded here or a rollout fails (its finished rollouts are kept);
        ``n`` is the block's number of rollouts."""
        where, n = worker_name(), len(block.jobs)
        try:
            from sim_eval.libero import evaluate  # a node without LIBERO or lerobot fails here, named

            if self._loaded != block.initargs:
                self._loaded = None
                evaluate._init(*block.initargs, threads=self.threads)
                self._loaded = block.initargs
        except Exception as e:  # noqa: BLE001 - reported with the checkpoint and the worker
            return {
                "key": block.key,
                "n": n,
                "worker": where,
                "error": f"cannot load {block.checkpoint}: {_why(e)}",
            }
        try:
            results = evaluate.run_block(list(block.jobs), skip_finished=True)
        except Exception as e:  # noqa: BLE001 - the finished rollouts of the block have their files
            return {"key": block.key, "n": n, "worker": where, "error": f"{block.label()} failed: {_why(e)}"}
        return {"key": block.key, "n": n, "worker": where, "results": results}


def _why(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}"


class RayEvalError(RuntimeError):
    """Evaluation on Ray could not finish; finished rollouts are on disk (a rerun goes on)."""


class EvalLost(RayEvalError):
    """A Ray evaluation actor was lost more often than ``ray.max_restarts`` allows."""


class CheckpointsFailed(RayEvalError):
    """Some checkpoints could not be evaluated (named, with the worker); the others were."""


class RayEvaluator:
    """A pool of ``EvalActor`` on Ray (joined or started from the ``ray`` config group)."""

    def __init__(self, ray_cfg: Any, n_actors: int | None = None) -> None:
        from ray.util import ActorPool

        from ars.common.ray_cluster import connect

        self._ray = ray = connect(ray_cfg)
        n = int(n_actors if n_actors is not None else ray_cfg.eval.actors)
        retries = int(ray_cfg.max_restarts)
        cls = ray.remote(EvalActor).options(
            num_cpus=ray_cfg.eval.num_cpus,
            num_gpus=ray_cfg.eval.num_gpus,
            max_restarts=retries,
            max_task_retries=retries,
        )
        threads = max(1, int(ray_cfg.eval.num_cpus))
        self.actors = [cls.remote(threads) for _ in range(n)]
        self._pool = ActorPool(self.actors)
        self.in_flight = 0

    def submit(self, block: Block) -> None:
        self._pool.submit(lambda actor, b: actor.run_block.remote(b), block)
        self.in_flight += 1

    def next_done(self, timeout: float | None = None) -> dict[str, Any] | None:
        """The next finished block's answer (``EvalActor.run_block``), None after ``timeout`` seconds."""
        if not self.in_flight:
            return None
        try:
            out = self._pool.get_next_unordered(timeout=timeout)
        except TimeoutError:
            return None
        except self._ray.exceptions.RayActorError as e:
            self.in_flight -= 1
            raise EvalLost(
                f"a Ray evaluation actor was lost more than ray.max_restarts times ({e}); finished rollouts "
                "are on disk: rerun the same command to go on"
            ) from None
        except self._ray.exceptions.RayError as e:  # out of memory, a lost object: not the block's own error
            self.in_flight -= 1
            raise RayEvalError(
                f"Ray failed a block of rollouts ({type(e).__name__}: {str(e)[:500]}); finished rollouts are "
                "on disk: rerun the same command to go on"
            ) from None
        self.in_flight -= 1
        return out

    def close(self) -> None:
        for a in self.actors:
            self._ray.kill(a)
        self.actors = []

    def __enter__(self) -> RayEvaluator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
