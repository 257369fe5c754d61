"""The review store: reviewers' decisions on scored episodes, in SQLite (WAL), append-only.

A decision is ``accept``, ``exclude`` (with a reason) or ``correct`` (segments in points 0..1000, see
``corrections.py``), by a named reviewer at a UTC time, for one episode named by dataset and the
dataset's own episode index, with the fingerprint of the episode's recorded data. Nothing is updated or
deleted (triggers refuse it): a newer decision on an episode supersedes the older ones, which stay as its
history. The store's revision is the id of its last decision, so a curation records exactly which
decisions it used. Several reviewers may write at once: SQLite serialises the writes, each is kept, in
order.

A store belongs to one dataset (the run config's ``dataset.name`` and its parts): opening it for another
is a ``ReviewStoreError`` naming both.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from ars.common.errors import ArsError

SCHEMA_VERSION = 1
KINDS = ("accept", "exclude", "correct")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS decisions (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    dataset TEXT NOT NULL,
    local_index INTEGER NOT NULL,
    fingerprint TEXT NOT NULL,
    kind TEXT NOT NULL CHECK (kind IN ('accept', 'exclude', 'correct')),
    reason TEXT NOT NULL DEFAULT '',
    segments TEXT,
    reviewer TEXT NOT NULL CHECK (length(reviewer) > 0),
    created_at TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS decisions_episode ON decisions (dataset, local_index, id);
CREATE TRIGGER IF NOT EXISTS decisions_no_update BEFORE UPDATE ON decisions
    BEGIN SELECT RAISE(ABORT, 'the review store is append-only: add a decision instead'); END;
CREATE TRIGGER IF NOT EXISTS decisions_no_delete BEFORE DELETE ON decisions
    BEGIN SELECT RAISE(ABORT, 'the review store is append-only: add a decision instead'); END;
"""


class ReviewStoreError(ArsError, ValueError):
    """A review store that cannot be used here (another dataset, another schema, not a review store)."""


@dataclass(frozen=True)
class Decision:
    id: int
    dataset: str
    local_index: int
    fingerprint: str
    kind: str  # accept | exclude | correct
    reason: str
    segments: list[dict] | None  # correct: [{start, end, start_value, end_value}] in points 0..1000
    reviewer: str
    created_at: str  # ISO 8601, UTC

    @property
    def episode(self) -> tuple[str, int]:
        return (self.dataset, self.local_index)

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass
class NewDecision:
    """What a reviewer submits (checked by the caller: segments by ``corrections.check_segments``)."""

    dataset: str
    local_index: int
    fingerprint: str
    kind: str
    reviewer: str
    reason: str = ""
    segments: list[dict] | None = field(default=None)


def dataset_identity(name: str, parts: list[str]) -> str:
    """What a store belongs to: the config's ``dataset.name`` and its datasets' names, in order."""
    return f"{name} [{', '.join(parts)}]"


class ReviewStore:
    """Decisions in ``path`` (created on first use) for dataset ``identity`` (``dataset_identity``)."""

    def __init__(self, path: Path, identity: str) -> None:
        self.path = Path(path)
        self.identity = identity
        self.path.parent.mkdir(parents=True, exist_ok=True)
        existed = self.path.is_file() and self.path.stat().st_size > 0
        try:
            with self._connect() as con:
                tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
                if existed and not {"meta", "decisions"} <= tables:
                    raise ReviewStoreError(
                        f"{self.path} is a database but not a review store (tables: "
                        f"{', '.join(sorted(tables))}); give another path"
                    )
                con.executescript(_SCHEMA)
                con.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
                con.execute("INSERT OR IGNORE INTO meta VALUES ('dataset', ?)", (identity,))
                meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
        except sqlite3.DatabaseError as e:
            raise ReviewStoreError(f"{self.path} is not a review store ({e}); give another path") from None
        if meta.get("schema_version") != str(SCHEMA_VERSION):
            raise ReviewStoreError(
                f"{self.path} has review store schema {meta.get('schema_version')}, this version reads "
                f"{SCHEMA_VERSION}"
            )
        if meta["dataset"] != identity:
            raise ReviewStoreError(
                f"{self.path} holds reviews of dataset {meta['dataset']!r}, not of this run's {identity!r}: "
                "give the review store made for this dataset (or a new path)"
            )

    @contextmanager
    def _connect(self) -> Iterator[sqlite3.Connection]:
        con = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        try:
            con.execute("PRAGMA journal_mode=WAL")
            con.execute("PRAGMA busy_timeout=30000")
            yield con
        finally:
            con.close()

    def add(self, d: NewDecision) -> Decision:
        """Append ``d``; returns it as stored (its id is the store's new revision)."""
        if d.kind not in KINDS:
            raise ValueError(f"kind={d.kind!r}: choose one of {', '.join(KINDS)}")
        if not d.reviewer.strip():
            raise ValueError("a decision needs the reviewer's name")
        if (d.kind == "correct") != bool(d.segments):
            raise ValueError("a correction carries segments, and only a correction does")
        now = datetime.now(UTC).isoformat(timespec="milliseconds")
        segs = json.dumps(d.segments) if d.segments else None
        with self._connect() as con:
            con.execute("BEGIN IMMEDIATE")
            cur = con.execute(
                "INSERT INTO decisions (dataset, local_index, fingerprint, kind, reason, segments, reviewer, "
                "created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    d.dataset,
                    int(d.local_index),
                    d.fingerprint,
                    d.kind,
                    d.reason.strip(),
                    segs,
                    d.reviewer.strip(),
                    now,
                ),
            )
            con.execute("COMMIT")
            new_id = int(cur.lastrowid)
        return Decision(
            new_id,
            d.dataset,
            int(d.local_index),
            d.fingerprint,
            d.kind,
            d.reason.strip(),
            d.segments,
            d.reviewer.strip(),
            now,
        )

    def _rows(self, where: str = "", args: tuple = ()) -> list[Decision]:
        with self._connect() as con:
            rows = con.execute(
                "SELECT id, dataset, local_index, fingerprint, kind, reason, segments, reviewer, created_at "
                f"FROM decisions {where} ORDER BY id",
                args,
            ).fetchall()
        return [Decision(*r[:6], json.loads(r[6]) if r[6] else None, *r[7:]) for r in rows]

    def history(self, dataset: str, local_index: int) -> list[Decision]:
        """Every decision on one episode, oldest first."""
        return self._rows("WHERE dataset = ? AND local_index = ?", (dataset, int(local_index)))

    def current(self, upto: int | None = None) -> dict[tuple[str, int], Decision]:
        """The decision in force per episode (the newest; with ``upto``, the newest up to that revision),
        by ``(dataset, local_index)``."""
        rows = self._rows() if upto is None else self._rows("WHERE id <= ?", (int(upto),))
        return {d.episode: d for d in rows}

    def revision(self) -> int:
        """The id of the last decision (0: none yet)."""
        with self._connect() as con:
            return int(con.execute("SELECT COALESCE(MAX(id), 0) FROM decisions").fetchone()[0])
