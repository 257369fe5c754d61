"""Fixtures for the real-robot tests: the store backends (SQLite, a throwaway PostgreSQL) and a store; the
helpers (the CLI as a user runs it, session specs) are in rr_helpers.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from real_robot.store import TrialStore


@pytest.fixture(scope="session")
def pg():
    """A throwaway PostgreSQL server for the test session (``tests/pg_server.py``); tests that use it carry
    the ``postgres`` marker (the ``parts`` plugin decides whether the server can run here)."""
    import pg_server

    server = pg_server.PgServer()
    yield server
    server.stop()


@pytest.fixture(params=["sqlite", pytest.param("postgresql", marks=pytest.mark.postgres)])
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
