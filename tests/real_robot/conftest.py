"""Fixtures for the real-robot tests: a store with sessions, and a way to run the CLI as a user would."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from real_robot.records import SessionSpec
from real_robot.store import TrialStore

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


@pytest.fixture(scope="session")
def pg():
    """A throwaway PostgreSQL server for the test session (``pg_server.py``). Without the server binaries
    or the driver the PostgreSQL tests skip, except under ``CI=true``, where that is a failure."""
    import pg_server

    why = pg_server.problem()
    if why is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI=true and the PostgreSQL tests cannot run: {why}", pytrace=False)
        pytest.skip(why)
    server = pg_server.PgServer()
    yield server
    server.stop()


@pytest.fixture(params=["sqlite", "postgresql"])
def db(request, tmp_path) -> Path | str:
    """The store the suite runs against: a SQLite file, or a fresh database on the test PostgreSQL server
    (its URL, password included)."""
    if request.param == "sqlite":
        return tmp_path / "cell.db"
    return request.getfixturevalue("pg").new_database()


@pytest.fixture
def sqlite_db(tmp_path) -> Path:
    """A SQLite store path, for what only SQLite has (the file, its pragmas, a path's folder)."""
    return tmp_path / "cell.db"


@pytest.fixture
def store(db):
    s = TrialStore.open(db)
    yield s
    s.close()
