"""What the subcommands share: where the store is, who is operating, one-line errors (exit status 2)."""

from __future__ import annotations

import getpass
import os
import re
import socket
import sys
from pathlib import Path

from ars.common.cli_args import Arg
from real_robot.store import StoreError, TrialStore

DB_ENV = "ARS_REAL_ROBOT_DB"
DEFAULT_DB = "real_robot.db"
LIMITS = Path(__file__).resolve().parents[2] / "configs" / "real_robot" / "limits.yaml"

DB_ARG = Arg(str, "", f"SQLite file of this cell or a SQLAlchemy URL (default ${DB_ENV} or ./{DEFAULT_DB})")


def db_target(value: str) -> str:
    return value or os.environ.get(DB_ENV) or DEFAULT_DB


def default_operator(value: str) -> str:
    if value:
        return value
    try:
        return getpass.getuser()
    except (KeyError, OSError):
        return "operator"


def default_cell(value: str) -> str:
    if value:
        return value
    name = re.sub(r"[^A-Za-z0-9_.+@-]", "-", socket.gethostname())[:64].strip("-")
    return name or "cell"


def fail(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return 2


def open_store(db: str, create: bool = False) -> TrialStore:
    """Raises StoreError (callers turn it into exit status 2)."""
    return TrialStore.open(db_target(db), create=create)


def output_dir(db: str, out: str) -> Path:
    """``out`` if given, else the SQLite file's folder (the current folder for a URL)."""
    if out:
        return Path(out)
    target = db_target(db)
    return Path.cwd() if "://" in target else Path(target).expanduser().resolve().parent


__all__ = [
    "DB_ARG",
    "LIMITS",
    "StoreError",
    "db_target",
    "default_cell",
    "default_operator",
    "fail",
    "open_store",
    "output_dir",
]
