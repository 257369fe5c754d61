"""A parquet table with its string metadata (``schema.metadata``, decoded), and integer metadata values
checked where they are read. Progress tables and metrics predictions files both read through here; each
caller maps :class:`TableFileError` to its own error family if it has one.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ars.common.errors import ArsError

if TYPE_CHECKING:
    import pandas as pd


class TableFileError(ArsError, ValueError):
    """A table file that cannot be used (unreadable, or a bad metadata value); the message names the file."""


class TableFileMissing(TableFileError, FileNotFoundError):
    """The table file does not exist."""


def read_table(path: Path, what: str, fix: str = "") -> tuple[pd.DataFrame, dict[str, str]]:
    """The table's rows and its metadata {key: value}. ``what`` names the file in errors ("progress table");
    ``fix`` is appended to the does-not-exist message (e.g. "; pass predictions=FILE.parquet")."""
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.is_file():
        raise TableFileMissing(f"{what} {path} does not exist{fix}")
    try:
        table = pq.read_table(path)
    except Exception as e:  # noqa: BLE001 - pyarrow raises several types for corrupt files
        raise TableFileError(f"{path} is not a readable parquet file ({e})") from None
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    return table.to_pandas(), meta


def int_meta(path: Path, meta: dict[str, str], key: str, lo: int | None = None, fix: str = "") -> int | None:
    """``meta[key]`` as an integer >= ``lo`` (None: any integer); None when the key is absent. Raises
    TableFileError naming the file, the key, the value and what is accepted, then ``fix``."""
    if key not in meta:
        return None
    raw = meta[key]
    try:
        value = int(raw)
    except ValueError:
        value = None
    if value is None or (lo is not None and value < lo):
        accepted = "an integer" if lo is None else "a positive integer" if lo == 1 else f"an integer >= {lo}"
        raise TableFileError(f"{path}: metadata {key}={raw!r} is not {accepted}{fix}")
    return value
