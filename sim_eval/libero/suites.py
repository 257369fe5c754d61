"""Per-suite facts of LIBERO as data (`app:libero-long-details`, LeRobot's TASK_SUITE_MAX_STEPS)."""

from __future__ import annotations

from dataclasses import dataclass

from ars.common.config import ConfigError


@dataclass(frozen=True)
class Suite:
    name: str
    max_steps: int  # policy control steps per episode, after the wait steps
    n_tasks: int
    n_init_states: int = 50  # benchmark initial states per task; rollout i uses state i mod 50
    wait_steps: int = 10  # no-op steps at episode start, not counted in max_steps
    hints: str | None = None  # task-hints file under configs/hints/


SUITES: dict[str, Suite] = {
    s.name: s
    for s in (
        Suite("libero_10", 520, 10, hints="libero_long.yaml"),
        Suite("libero_spatial", 280, 10),
        Suite("libero_object", 280, 10),
        Suite("libero_goal", 300, 10),
        Suite("libero_90", 400, 90),
    )
}


def get_suite(name: str) -> Suite:
    """The suite called ``name``; an unknown one raises ConfigError listing the known suites."""
    if name not in SUITES:
        raise ConfigError(f"suite={name!r}: unknown LIBERO suite; known suites: {', '.join(SUITES)}")
    return SUITES[name]
