"""Database connections for the trial store: a SQLite file per cell (default) or a SQLAlchemy URL.

SQLite is opened in WAL mode with ``synchronous=FULL`` (a committed trial survives a power cut, not
only a killed process) and every transaction starts with ``BEGIN IMMEDIATE``, so two writers queue on
the file lock instead of failing half-way through a read-then-write. WAL needs a local disk: keep the
file off network shares (use a PostgreSQL URL when several cells log to one place).
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

from sqlalchemy import Connection, Engine, create_engine, event, make_url
from sqlalchemy.exc import ArgumentError, NoSuchModuleError

from ars.common.errors import ArsError

BUSY_TIMEOUT_MS = 60_000


class StoreOpenError(ArsError, ValueError):
    pass


def is_url(target: str | Path) -> bool:
    return isinstance(target, str) and "://" in target


def display(target: str | Path) -> str:
    """The store for messages: a URL with its password hidden, or the path."""
    if not is_url(target):
        return str(target)
    try:
        return make_url(str(target)).render_as_string(hide_password=True)
    except ArgumentError:
        return "<unparsable URL>"


def hide(message: str, target: str | Path) -> str:
    """``message`` with the URL's password, should a driver repeat it, replaced by ***."""
    if not is_url(target):
        return message
    try:
        password = make_url(str(target)).password
    except ArgumentError:
        return message
    return message.replace(str(password), "***") if password else message


def _sqlite_pragmas(dbapi_conn: sqlite3.Connection, _record: object) -> None:
    dbapi_conn.isolation_level = None  # transactions are begun explicitly below, not by the driver
    cur = dbapi_conn.cursor()
    cur.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
    cur.execute("PRAGMA journal_mode = WAL")
    cur.execute("PRAGMA synchronous = FULL")
    cur.execute("PRAGMA foreign_keys = ON")
    cur.close()


def _begin(conn: Connection) -> None:
    # Writers take the lock up front so two of them never both read, then both try to upgrade.
    conn.exec_driver_sql("BEGIN" if conn.get_execution_options().get("rr_read") else "BEGIN IMMEDIATE")


def make_engine(target: str | Path, create: bool) -> Engine:
    """An engine for a SQLite path or a SQLAlchemy URL (``postgresql+psycopg://user@host/db``).

    ``create=False`` refuses a SQLite path that does not exist yet (reading commands must not make an
    empty store by a typo).
    """
    path: Path | None = None
    if not is_url(target):
        path = Path(target).expanduser()
        url = f"sqlite:///{path.resolve()}"
    else:
        url = str(target)
        try:
            parsed = make_url(url)
        except ArgumentError as e:
            raise StoreOpenError(f"db={display(target)}: not a usable SQLAlchemy URL ({e})") from None
        if parsed.get_backend_name() == "sqlite" and parsed.database not in (None, "", ":memory:"):
            path = Path(parsed.database)
    if path is not None:
        if not create and not path.exists():
            raise StoreOpenError(
                f"db={target}: no trial store there; start a session first "
                "(python -m real_robot session start db=... config=... checkpoint=...)"
            )
        path.parent.mkdir(parents=True, exist_ok=True)
    try:
        engine = create_engine(
            url, connect_args={"timeout": BUSY_TIMEOUT_MS / 1000} if url.startswith("sqlite") else {}
        )
    except (ArgumentError, NoSuchModuleError) as e:
        raise StoreOpenError(f"db={display(target)}: not a usable SQLAlchemy URL ({e})") from None
    except ModuleNotFoundError as e:
        raise StoreOpenError(
            f"db={display(target)}: the database driver {e.name} is not installed; "
            "for PostgreSQL: pip install 'psycopg[binary]'"
        ) from None
    if engine.dialect.name == "sqlite":
        event.listen(engine, "connect", _sqlite_pragmas)
        event.listen(engine, "begin", _begin)
    return engine
