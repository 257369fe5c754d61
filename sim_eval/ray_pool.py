"""A pool of evaluation actors on Ray (``eval.executor=ray``), shared by the LIBERO and ManiSkill evaluators.

An evaluation actor is any class with ``run_block(block) -> dict`` answering ``{"key", "n", "worker",
"results" | "error"}``: ``key`` names what the block belongs to (the caller's checkpoint evaluation),
``n`` is its number of rollouts, ``worker`` is ``host:pid``, and a block that cannot run (the checkpoint
does not load on that worker, a rollout raises) answers ``error`` instead of raising, so the caller can
name it and go on with the other checkpoints. The actor writes each rollout's result file atomically as
it finishes and skips rollouts that already have one, so the block Ray retries after a lost actor runs
only what was in flight.

``RayEvaluator`` is the driver side: a ``ray.util.ActorPool`` of ``ray.eval.actors`` actors, each asking
``ray.eval.num_cpus`` CPUs and ``ray.eval.num_gpus`` GPUs, restarted (and their task retried) up to
``ray.max_restarts`` times by Ray itself. Blocks go in with ``submit`` at any time (a watcher adds
checkpoints as training writes them) and come out finished with ``next_done``.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable
from typing import Any

from ars.common.errors import ArsError


def worker_name() -> str:
    """``host:pid`` of this process (the worker a failure is reported with)."""
    return f"{socket.gethostname()}:{os.getpid()}"


def describe(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}"


def answer_block(
    key: str, n: int, what: str, label: str, load: Callable[[], Any], run: Callable[[], dict]
) -> dict:
    """An actor's answer for one block of ``n`` rollouts: ``load()`` (the checkpoint, the scene), then
    ``run()``, whose dict is merged into ``{"key", "n", "worker"}``. A failure of either is the answer's
    ``error`` instead (``cannot load <what>: ...`` or ``<label> failed: ...``), never an exception, so the
    driver can name it and go on with the other checkpoints."""
    base = {"key": key, "n": n, "worker": worker_name()}
    try:
        load()
    except Exception as e:  # noqa: BLE001 - reported with the checkpoint and the worker
        return {**base, "error": f"cannot load {what}: {describe(e)}"}
    try:
        return {**base, **run()}
    except Exception as e:  # noqa: BLE001 - the block's finished rollouts have their files
        return {**base, "error": f"{label} failed: {describe(e)}"}


class RayEvalError(ArsError, RuntimeError):
    """Evaluation on Ray could not finish; finished rollouts are on disk (a rerun goes on)."""


class EvalLost(RayEvalError):
    """A Ray evaluation actor was lost more often than ``ray.max_restarts`` allows."""


class CheckpointsFailed(RayEvalError):
    """Some checkpoints could not be evaluated (named, with the worker); the others were."""


class RayEvaluator:
    """A pool of ``actor_cls`` actors on Ray (joined or started from the ``ray`` config group); each is
    built as ``actor_cls(threads)`` with ``threads`` the CPUs Ray gives it."""

    def __init__(self, ray_cfg: Any, actor_cls: type, n_actors: int | None = None) -> None:
        from ray.util import ActorPool

        from ars.common.ray_cluster import connect, fitting_actors

        self._ray = ray = connect(ray_cfg)
        wanted = int(n_actors if n_actors is not None else ray_cfg.eval.actors)
        n = fitting_actors(ray, "eval", wanted, ray_cfg.eval.num_cpus, ray_cfg.eval.num_gpus)
        retries = int(ray_cfg.max_restarts)
        cls = ray.remote(actor_cls).options(
            num_cpus=ray_cfg.eval.num_cpus,
            num_gpus=ray_cfg.eval.num_gpus,
            max_restarts=retries,
            max_task_retries=retries,
        )
        threads = max(1, int(ray_cfg.eval.num_cpus))
        self.actors = [cls.remote(threads) for _ in range(n)]
        self._pool = ActorPool(self.actors)
        self.in_flight = 0

    def submit(self, block: Any) -> None:
        self._pool.submit(lambda actor, b: actor.run_block.remote(b), block)
        self.in_flight += 1

    def next_done(self, timeout: float | None = None) -> dict[str, Any] | None:
        """The next finished block's answer (``run_block``'s dict), None after ``timeout`` seconds."""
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
