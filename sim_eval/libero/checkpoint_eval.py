"""What a sweep evaluates (``Settings``, one ``CheckpointEval`` per checkpoint), and the local way to
evaluate one (``evaluate_local``); ``sim_eval.libero.ray_sweep`` evaluates the same items on Ray."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from sim_eval.libero.ray_eval import DEFAULT_BLOCK
from sim_eval.libero.suites import Suite


@dataclass(frozen=True)
class Settings:
    """What every checkpoint of a sweep is evaluated with (as ``sim_eval.libero.evaluate``'s keys)."""

    suite: Suite
    rollouts: int
    tasks: list[int] | None
    seed: int
    max_steps: int  # 0 = the suite's
    videos: int
    image_size: int
    block: int = DEFAULT_BLOCK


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
    item: CheckpointEval, s: Settings, workers: int, progress: bool = True
) -> tuple[dict, Path]:
    """(result, path) of ``item`` evaluated by local worker processes (``evaluate_checkpoint``)."""
    from sim_eval.libero.evaluate import evaluate_checkpoint

    return evaluate_checkpoint(
        item.checkpoint,
        item.out,
        s.suite,
        rollouts=s.rollouts,
        tasks=s.tasks,
        workers=workers,
        seed=s.seed,
        max_steps=s.max_steps,
        videos=s.videos,
        image_size=s.image_size,
        method=item.method,
        train_seed=item.train_seed,
        step=item.step,
        extra=item.extra,
        progress=progress,
    )
