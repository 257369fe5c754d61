"""The evaluate stage: roll out every checkpoint of the run's train stage in the simulator ``eval.kind``
names; each evaluator writes under ``<run_dir>/evaluate/`` and returns the stage's report entry.

``maniskill`` (the embedded scene): :mod:`sim_eval.maniskill.stage`; ``libero``: :mod:`sim_eval.libero.stage`;
``real_robot`` (a lab's own data, no simulator): :mod:`sim_eval.real_robot_session` writes the trial session.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def run(cfg: Any, run_dir: Path) -> dict[str, Any]:
    """Evaluate the checkpoints with the evaluator of ``cfg.eval.kind`` (checked by sim_eval.run_config)."""
    if cfg.eval.kind == "real_robot":
        from sim_eval import real_robot_session

        return real_robot_session.run(cfg, run_dir)
    if cfg.eval.kind == "libero":
        from sim_eval.libero import stage
    else:
        from sim_eval.maniskill import stage
    return stage.run(cfg, run_dir)
