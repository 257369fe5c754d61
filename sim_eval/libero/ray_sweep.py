"""Checkpoint evaluations on a ``RayEvaluator``: blocks of every checkpoint in flight at once.

``RaySweep.add`` plans a checkpoint's rollouts, skips those with a result file, and submits the rest as
blocks to the shared actor pool, so actors move from one checkpoint to the next without waiting for the
slowest block (the watcher adds checkpoints while earlier ones run). ``RaySweep.drain`` takes finished
blocks as they come; when the last block of a checkpoint is in, its ``step_<n>.json`` is written from
the rollout files on disk, in the layout ``python -m sim_eval.aggregate`` reads. A checkpoint with a
failed block (it does not load on a worker, a rollout raises) gets no result file: it is reported with
the worker, the others go on, and a rerun evaluates only its unfinished rollouts.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sim_eval.libero.checkpoint_eval import CheckpointEval
from sim_eval.libero.evaluate import finished_result, plan, result_path, write_result
from sim_eval.libero.ray_eval import EvalActor, blocks_of
from sim_eval.libero.settings import LiberoSettings
from sim_eval.ray_pool import CheckpointsFailed, RayEvaluator


@dataclass
class Outcome:
    """A checkpoint evaluation that ended: its result and file, or why it failed (``error``)."""

    item: CheckpointEval
    result: dict | None = None
    path: Path | None = None
    error: str | None = None


@dataclass
class _Open:
    item: CheckpointEval
    left: int
    errors: list[str] = field(default_factory=list)


class RaySweep:
    """Checkpoint evaluations sharing one ``RayEvaluator``; ``on_rollout`` is called per finished block
    with its number of rollouts (a progress bar)."""

    def __init__(
        self,
        evaluator: RayEvaluator,
        settings: LiberoSettings,
        on_rollouts: Callable[[int], Any] | None = None,
    ) -> None:
        self.evaluator, self.settings = evaluator, settings
        self.on_rollouts = on_rollouts or (lambda n: None)
        self._open: dict[str, _Open] = {}
        self.queued_rollouts = 0  # submitted, not come back yet

    @property
    def busy(self) -> bool:
        return bool(self._open)

    def is_open(self, item: CheckpointEval) -> bool:
        return str(item.path) in self._open

    def add(self, item: CheckpointEval) -> Outcome | None:
        """Submit the unfinished rollouts of ``item``; an Outcome at once when nothing is left to run
        (the result file exists, or every rollout has its file). Raises ValueError when the result file
        belongs to another checkpoint."""
        key = str(item.path)
        if key in self._open:
            return None
        old = finished_result(item.path, item.checkpoint)
        if old is not None:
            return Outcome(item, old, item.path)
        s = self.settings
        jobs = plan(s.suite.n_tasks, s.tasks, s.rollouts, s.seed)
        todo = [j for j in jobs if not result_path(item.work, j).is_file()]
        if not todo:
            return self._finish(item)
        initargs = s.initargs(item.checkpoint, item.work)
        blocks = blocks_of(key, initargs, todo, s.block)
        self._open[key] = _Open(item, len(blocks))
        self.queued_rollouts += len(todo)
        for b in blocks:
            self.evaluator.submit(b)
        return None

    def drain(self, timeout: float | None) -> list[Outcome]:
        """Outcomes of the checkpoints that ended while blocks came in for ``timeout`` seconds; with
        None, until at least one checkpoint ended (and whatever else has already finished)."""
        out: list[Outcome] = []
        deadline = None if timeout is None else time.monotonic() + timeout
        while self._open:
            if deadline is None:
                wait = 0.0 if out else None
            else:
                wait = max(0.0, deadline - time.monotonic())
            answer = self.evaluator.next_done(timeout=wait)
            if answer is None:
                break
            state = self._open[answer["key"]]
            state.left -= 1
            self.queued_rollouts -= answer["n"]
            if "error" in answer:
                state.errors.append(f"{answer['error']} (worker {answer['worker']})")
            else:
                self.on_rollouts(len(answer["results"]))
            if state.left == 0:
                del self._open[answer["key"]]
                out.append(self._finish(state.item, state.errors))
        return out

    def _finish(self, item: CheckpointEval, errors: list[str] | None = None) -> Outcome:
        if errors:
            return Outcome(item, error=f"{len(errors)} block(s) failed; first: {errors[0]}")
        s = self.settings
        jobs = plan(s.suite.n_tasks, s.tasks, s.rollouts, s.seed)
        results = [json.loads(result_path(item.work, j).read_text()) for j in jobs]
        result, path = write_result(
            item.path,
            results,
            item.checkpoint,
            s.suite,
            s.seed,
            item.method,
            item.train_seed,
            item.step,
            item.extra,
        )
        return Outcome(item, result, path)


def run_all(
    ray_cfg: Any, settings: LiberoSettings, items: list[CheckpointEval], progress: bool = True
) -> list[dict]:
    """Results of ``items`` (in order), evaluated together on a new pool of Ray actors; raises
    CheckpointsFailed naming every checkpoint that failed, after the others have finished."""
    from ars.common.progress import progress_bar

    outcomes: dict[str, Outcome] = {}
    bar = None
    try:
        with RayEvaluator(ray_cfg, EvalActor) as evaluator:
            bar = progress_bar(
                total=0, desc=f"LIBERO {settings.suite.name} (Ray)", unit="rollout", disable=not progress
            )
            sweep = RaySweep(evaluator, settings, on_rollouts=bar.update)
            for item in items:
                o = sweep.add(item)
                if o is not None:
                    outcomes[str(item.path)] = o
            bar.total = sweep.queued_rollouts
            bar.refresh()
            while sweep.busy:
                for o in sweep.drain(timeout=None):
                    outcomes[str(o.item.path)] = o
    finally:
        if bar is not None:
            bar.close()
    failed = [o for o in outcomes.values() if o.error]
    if failed:
        names = "; ".join(f"step {o.item.step} ({o.item.checkpoint}): {o.error}" for o in failed)
        raise CheckpointsFailed(
            f"{len(failed)} of {len(items)} checkpoint(s) could not be evaluated: {names}. The others have "
            "their results; fix the cause and rerun (finished rollouts are kept)"
        )
    return [outcomes[str(i.path)].result for i in items]
