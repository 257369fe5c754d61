"""Tables of the trial store and their migrations (SQLAlchemy Core; SQLite and PostgreSQL).

The schema version lives in ``rr_meta`` (key ``schema_version``). Opening a store applies every missing
migration in one transaction, so a store is never left half-migrated; a store written by a newer version
of this code is refused rather than guessed at. Table names carry an ``rr_`` prefix so the tables can share
a PostgreSQL database with other tools.

- v1: sessions and trial records (append-only, one row per revision of a trial).
- v2: interleaved plans (a named, seeded schedule over several sessions, optionally blind).
"""

from __future__ import annotations

from collections.abc import Callable

from sqlalchemy import (
    BigInteger,
    Boolean,
    CheckConstraint,
    Column,
    Connection,
    Float,
    ForeignKey,
    Index,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
    inspect,
    select,
    text,
)

from ars.common.errors import ArsError

SCHEMA_VERSION = 2

metadata = MetaData()

meta = Table(
    "rr_meta",
    metadata,
    Column("key", String(64), primary_key=True),
    Column("value", Text, nullable=False),
)

sessions = Table(
    "rr_sessions",
    metadata,
    Column("session_id", String(32), primary_key=True),
    Column("config", String(64), nullable=False, unique=True),
    Column("label", Text),
    Column("checkpoint", Text, nullable=False),
    Column("checkpoint_step", BigInteger),
    Column("seed", BigInteger, nullable=False),
    Column("task", String(64), nullable=False),
    Column("planned_trials", Integer, nullable=False),
    Column("cell", String(64), nullable=False),
    Column("created_by", Text, nullable=False),
    Column("created_at", String(32), nullable=False),  # ISO-8601 UTC
    CheckConstraint("planned_trials > 0", name="rr_sessions_planned_positive"),
)

trials = Table(
    "rr_trials",
    metadata,
    Column("record_id", String(32), primary_key=True),
    Column("session_id", String(32), ForeignKey("rr_sessions.session_id"), nullable=False),
    Column("trial_index", Integer, nullable=False),
    Column("revision", Integer, nullable=False),  # 0 = first record; n supersedes n - 1
    Column("supersedes", String(32)),
    Column("outcome", String(16), nullable=False),
    Column("decided_by", String(16), nullable=False),
    Column("reason", Text),
    Column("note", Text),
    Column("operator", Text, nullable=False),
    Column("start_time", String(32)),  # ISO-8601 UTC
    Column("end_time", String(32)),
    Column("duration_s", Float),
    Column("video", Text),
    Column("recording", Text),
    Column("telemetry", Text),  # JSON
    Column("content_hash", String(64), nullable=False),
    Column("logged_at", String(32), nullable=False),  # store clock, ISO-8601 UTC
    Column("logged_from", Text, nullable=False),  # host:pid of the writer
    UniqueConstraint("session_id", "trial_index", "revision", name="rr_trials_one_per_revision"),
    CheckConstraint("trial_index >= 0", name="rr_trials_index_nonnegative"),
    CheckConstraint("outcome IN ('success', 'failure', 'timeout', 'aborted')", name="rr_trials_outcome"),
    CheckConstraint("duration_s IS NULL OR duration_s >= 0", name="rr_trials_duration_nonnegative"),
)
Index("rr_trials_by_trial", trials.c.session_id, trials.c.trial_index)

plans = Table(
    "rr_plans",
    metadata,
    Column("name", String(64), primary_key=True),
    Column("configs", Text, nullable=False),  # JSON list, schedule order of the shuffle input
    Column("seed", BigInteger, nullable=False),
    Column("blind", Boolean, nullable=False),
    Column("created_at", String(32), nullable=False),
)


def _v1(conn: Connection) -> None:
    metadata.create_all(conn, tables=[sessions, trials])


def _v2(conn: Connection) -> None:
    metadata.create_all(conn, tables=[plans])


MIGRATIONS: dict[int, Callable[[Connection], None]] = {1: _v1, 2: _v2}


class SchemaError(ArsError, RuntimeError):
    pass


def version(conn: Connection) -> int:
    """The store's schema version; 0 for an empty database. Reads only."""
    if not inspect(conn).has_table(meta.name):
        return 0
    row = conn.execute(select(meta.c.value).where(meta.c.key == "schema_version")).scalar()
    return int(row) if row is not None else 0


def migrate(conn: Connection, target: int = SCHEMA_VERSION) -> int:
    """Bring the store to ``target`` inside the caller's transaction; returns the version found."""
    if conn.dialect.name == "postgresql":
        # Serialise concurrent first opens; SQLite gets the same from BEGIN IMMEDIATE.
        conn.execute(text("SELECT pg_advisory_xact_lock(7244001)"))
    meta.create(conn, checkfirst=True)
    found = version(conn)
    if found > SCHEMA_VERSION:
        raise SchemaError(
            f"the store has schema v{found}, newer than this ars-learn (v{SCHEMA_VERSION}); upgrade ars-learn"
        )
    for v in range(found + 1, target + 1):
        MIGRATIONS[v](conn)
        if v == 1:
            conn.execute(meta.insert().values(key="schema_version", value="1"))
        else:
            conn.execute(meta.update().where(meta.c.key == "schema_version").values(value=str(v)))
    return found
