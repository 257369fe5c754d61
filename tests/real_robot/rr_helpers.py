"""Helpers for the real-robot tests: a way to run the CLI as a user would, and session specs. (A module of
its own, not conftest.py: ``from conftest import`` finds whichever conftest was imported first.)"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from real_robot.records import SessionSpec

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


def cli_env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("ARS_REAL_ROBOT_DB", None)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(HERE)])
    env["PYTHONUNBUFFERED"] = "1"
    return env


def run_cli(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    """``python -m real_robot ARGS`` in a subprocess from the repository root."""
    return subprocess.run(
        [sys.executable, "-m", "real_robot", *args],
        cwd=REPO,
        env=cli_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def make_spec(config: str = "ars_ref", trials: int = 200, **kw) -> SessionSpec:
    kw.setdefault("checkpoint", f"ckpt/{config}/200000")
    kw.setdefault("checkpoint_step", 200_000)
    kw.setdefault("seed", 0)
    return SessionSpec(config=config, planned_trials=trials, operator="tester", **kw)
