"""ManiSkill evaluation in local worker processes (``eval.executor=local``, ``eval.workers`` > 1).

The same unit of work as on Ray (``ray_eval.StatesBlock``) and the same worker (``ray_eval.SceneActor``,
one scene and the last checkpoint loaded per process, one torch thread), run by the standard library's
process pool instead of Ray's actors: SAPIEN steps one scene in one thread, so on a machine with N cores N
processes evaluate about N times as many episodes per second. Every episode's file is written atomically
as it ends and every episode starts from a rebuilt scene, so which process ran an episode changes nothing
in it (tests/sim_eval/test_chain.py compares the episodes with those of one process).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from sim_eval.maniskill.ray_eval import BlockTally, SceneActor, StatesBlock
from sim_eval.ray_pool import RayEvalError

_WORKER: SceneActor | None = None


class EvalWorkerLost(RayEvalError):
    """A local evaluation process died (killed, out of memory); finished episodes keep their files. (It
    shares the evaluation errors' base, which the entry points report by message.)"""


def _start() -> None:
    global _WORKER
    _WORKER = SceneActor(threads=1)


def _run(block: StatesBlock) -> dict[str, Any]:
    assert _WORKER is not None, "the pool initializer did not run"
    return _WORKER.run_block(block)


def evaluate_in_processes(
    workers: int,
    blocks: list[StatesBlock],
    on_block: Callable[[dict], Any] | None = None,
    on_checkpoint: Callable[[str, dict], Any] | None = None,
) -> dict[str, str]:
    """Run ``blocks`` in ``workers`` spawned processes; the answers go through the same ``BlockTally`` as
    on Ray (returns the first failure of each key that had one; the callbacks as in ``evaluate_all``).
    Raises EvalWorkerLost when a process dies."""
    tally = BlockTally(blocks, on_block, on_checkpoint)
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_start) as pool:
        pending = {pool.submit(_run, b) for b in blocks}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    tally.take(f.result())
        except BrokenProcessPool as e:
            raise EvalWorkerLost(
                f"an evaluation process died ({e}); the finished episodes are kept: rerun to go on, or "
                "set eval.workers=1 to evaluate in this process"
            ) from None
    return tally.errors
