"""How a LIBERO run drives the simulator (``LiberoSettings``): the suite, rollouts per task, which tasks,
the seed, the step cap, videos, camera size and Ray block size, checked once where they enter, and shared
by the evaluation (``sim_eval.libero.evaluate``), the collection (``sim_eval.datagen.libero_collect``),
the sweep and the train stage's evaluation. ``settings_args`` gives their command-line keys, so each command
declares them once.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ars.common.cli_args import Arg
from ars.common.config import ConfigError
from sim_eval.libero.suites import Suite, get_suite

DEFAULT_BLOCK = 10  # rollouts per Ray block: short enough to spread 10 tasks x 100 over many actors


def parse_tasks(text: str) -> list[int] | None:
    """``all`` -> None, ``0,3`` -> [0, 3]; a bad list raises ConfigError naming it."""
    if text == "all":
        return None
    try:
        return [int(t) for t in text.split(",")]
    except ValueError:
        raise ConfigError(f"tasks={text!r}: give all or task ids such as 0,3") from None


def check_tasks(tasks: list[int] | None, n_tasks: int) -> None:
    """Refuse task ids outside 0..n_tasks-1 (None: every task)."""
    bad = [t for t in tasks or [] if not 0 <= t < n_tasks]
    if bad:
        raise ConfigError(f"tasks {bad} outside 0..{n_tasks - 1}")


@dataclass(frozen=True)
class LiberoSettings:
    """What every rollout of a LIBERO run uses. ``max_steps`` (control steps per rollout, 0 = the suite's),
    ``videos`` (rollouts per task saved as video), ``image_size`` (square camera, pixels), ``block``
    (consecutive rollouts per unit of work on Ray)."""

    suite: Suite
    rollouts: int
    tasks: list[int] | None  # task ids; None = every task of the suite
    seed: int
    max_steps: int = 0
    videos: int = 0
    image_size: int = 256
    block: int = DEFAULT_BLOCK

    def __post_init__(self) -> None:
        if self.rollouts < 1:
            raise ConfigError(f"rollouts={self.rollouts}: give at least 1 rollout per task")
        check_tasks(self.tasks, self.suite.n_tasks)
        if self.max_steps < 0:
            raise ConfigError(f"max_steps={self.max_steps}: give 0 (the suite's) or more control steps")
        if self.videos < 0:
            raise ConfigError(f"videos={self.videos}: give 0 (none) or more rollouts per task")
        if self.image_size < 1:
            raise ConfigError(f"image_size={self.image_size}: give the camera size in pixels, e.g. 256")
        if self.block < 1:
            raise ConfigError(f"block={self.block}: give at least 1 rollout per block")

    @classmethod
    def from_args(cls, a: Mapping[str, Any]) -> LiberoSettings:
        """From parsed command-line keys (``settings_args``); ``videos`` and ``block`` are optional."""
        return cls(
            get_suite(a["suite"]),
            a["rollouts"],
            parse_tasks(a["tasks"]),
            a["seed"],
            a["max_steps"],
            a.get("videos", 0),
            a["image_size"],
            a.get("block", DEFAULT_BLOCK),
        )

    @property
    def steps(self) -> int:
        """The control-step cap each rollout runs under (``max_steps``, else the suite's)."""
        return self.max_steps or self.suite.max_steps

    def initargs(self, checkpoint: Path | str, work: Path | str) -> tuple:
        """``sim_eval.libero.evaluate._init``'s arguments for ``checkpoint`` with results into ``work``."""
        return (str(checkpoint), self.suite.name, self.image_size, self.steps, self.videos, str(work))


def settings_args(rollouts: int, seed: int, what: str, videos: bool = True) -> dict[str, Arg]:
    """The command-line keys of :class:`LiberoSettings` (without ``block``) for a command whose rollouts
    default to ``rollouts`` per task and whose ``what`` seed ("evaluation") defaults to ``seed``."""
    spec = {
        "suite": Arg(str, "libero_10", "LIBERO suite"),
        "rollouts": Arg(int, rollouts, "rollouts per task"),
        "tasks": Arg(str, "all", "all, or task ids such as 0,3"),
        "seed": Arg(int, seed, f"{what} seed"),
        "max_steps": Arg(int, 0, "control steps per rollout; 0 = the suite's"),
        "image_size": Arg(int, 256, "camera resolution (LeRobot's LIBERO policies use 256)"),
    }
    if videos:
        spec["videos"] = Arg(int, 2, "rollouts per task saved as video")
    return spec


def from_eval(e: Any) -> LiberoSettings:
    """The settings of ``eval.kind=libero`` from the ``eval`` group (``eval.libero.*`` and ``eval.seed``):
    built by the config check before anything runs and again by the stage, so both check the same way.
    A bad value raises ConfigError naming its ``eval.libero.`` key."""
    lib = e.libero
    try:
        return LiberoSettings(
            get_suite(lib.suite),
            lib.rollouts,
            parse_tasks(lib.tasks),
            e.seed,
            lib.max_steps,
            lib.videos,
            lib.image_size,
            lib.block,
        )
    except ConfigError as err:
        raise ConfigError(f"eval.libero.{err}") from None
