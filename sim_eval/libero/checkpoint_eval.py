"""What a sweep evaluates (``sim_eval.libero.settings.LiberoSettings``; one ``CheckpointEval`` per
checkpoint), and the local way to evaluate one (``evaluate_local``);
``sim_eval.libero.ray_sweep`` evaluates the same items on Ray."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from sim_eval.libero.settings import LiberoSettings


@dataclass(frozen=True)
class CheckpointEval:
    """One checkpoint to evaluate into ``out/step_<step>.json`` (rollouts under ``out/step_<step>/``)."""

    checkpoint: Path
    out: Path
    method: str
    train_seed: int
    step: int
    extra: dict = field(default_factory=dict)

    @property
    def path(self) -> Path:
        return Path(self.out) / f"step_{self.step}.json"

    @property
    def work(self) -> Path:
        return Path(self.out) / f"step_{self.step}"


def evaluate_local(
    item: CheckpointEval, s: LiberoSettings, workers: int, progress: bool = True
) -> tuple[dict, Path]:
    """(result, path) of ``item`` evaluated by local worker processes (``evaluate_checkpoint``)."""
    from sim_eval.libero.evaluate import evaluate_checkpoint

    return evaluate_checkpoint(
        item.checkpoint,
        item.out,
        s,
        workers=workers,
        method=item.method,
        train_seed=item.train_seed,
        step=item.step,
        extra=item.extra,
        progress=progress,
    )
