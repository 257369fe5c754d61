"""The durable trial store: sessions, append-only trial records, interleaved plans.

Write rules (each write is one transaction, serialised per store on SQLite and per session on PostgreSQL):

- the first record of a trial is inserted as revision 0;
- writing a record identical to one already stored for that trial is a no-op success (a retry after a
  crash or a timeout cannot create a duplicate);
- a *different* record for a trial that has one is refused (``TrialConflict``) unless ``supersede=True``,
  which appends a new revision pointing at the one it replaces. Nothing is ever updated in place: the
  history of a trial is its audit trail, and its current record is the highest revision.
"""

from __future__ import annotations

import json
import os
import socket
import uuid
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from sqlalchemy import Connection, func, select
from sqlalchemy.exc import DBAPIError, IntegrityError

from ars.common.errors import ArsError
from real_robot import times
from real_robot.engine import StoreOpenError, display, hide, make_engine
from real_robot.records import RecordError, SessionSpec, TrialRecord, check_in_session, check_name
from real_robot.schema import SCHEMA_VERSION, SchemaError, migrate, plans, sessions, trials, version
from real_robot.store_rows import (
    HistoryRow,
    Plan,
    Session,
    StoredTrial,
    WriteResult,
    plan_from_row,
    session_from_row,
    stored_from_row,
    trial_row,
)

__all__ = ["TrialStore", "StoreError", "TrialConflict", "StoredTrial", "Session", "Plan", "WriteResult"]


class StoreError(ArsError, ValueError):
    """A refused store operation; the message names the field and the fix."""


class TrialConflict(StoreError):
    pass


def _writer_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


class TrialStore:
    """Open with ``TrialStore.open(path_or_url)``; ``create=False`` refuses a SQLite file that is missing."""

    def __init__(self, target: str | Path, create: bool = True):
        self.target = str(target)
        try:
            self.engine = make_engine(target, create=create)
            with self._read() as conn:  # a current store is opened without taking the write lock
                self.found_version = version(conn)
            if self.found_version != SCHEMA_VERSION:
                with self.engine.begin() as conn:
                    self.found_version = migrate(conn)
        except SchemaError as e:
            raise StoreError(f"db={display(target)}: {e}") from None
        except StoreOpenError as e:
            raise StoreError(str(e)) from None
        except DBAPIError as e:  # unreachable server, unreadable file, not a database
            raise StoreError(
                f"db={display(target)}: cannot open the trial store ({hide(str(e.orig), target)})"
            ) from None

    @classmethod
    def open(cls, target: str | Path, create: bool = True) -> TrialStore:
        return cls(target, create)

    @contextmanager
    def _read(self) -> Iterator[Connection]:
        """A read transaction (plain BEGIN: it neither takes nor waits for the SQLite write lock)."""
        with self.engine.connect() as conn:
            conn.execution_options(rr_read=True)
            with conn.begin():
                yield conn

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> TrialStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def where(self) -> str:
        """The store for messages, with any password hidden."""
        return display(self.target)

    @property
    def backend(self) -> str:
        return self.engine.dialect.name

    def schema_version(self) -> int:
        with self._read() as conn:
            return version(conn)

    # sessions ---------------------------------------------------------------------------------------

    def create_session(self, spec: SessionSpec) -> tuple[Session, bool]:
        """Create the session for ``spec.config``; returns (session, created). A session with the same
        identity (checkpoint, step, seed, task, trials) is returned as is, so a second start resumes."""
        for _ in range(3):
            existing = self.session(spec.config)
            if existing is not None:
                old, new = existing.spec.identity(), spec.identity()
                diff = [k for k in new if old[k] != new[k]]
                if diff:
                    k = diff[0]
                    raise StoreError(
                        f"{k}: config {spec.config!r} already has a session with {k}={old[k]!r} (not "
                        f"{new[k]!r}); resume it with the same values or evaluate under another config= name"
                    )
                return existing, False
            sid = uuid.uuid4().hex
            now = times.utc_now()
            try:
                with self.engine.begin() as conn:
                    conn.execute(
                        sessions.insert().values(
                            session_id=sid,
                            config=spec.config,
                            label=spec.label,
                            checkpoint=spec.checkpoint,
                            checkpoint_step=spec.checkpoint_step,
                            seed=spec.seed,
                            task=spec.task,
                            planned_trials=spec.planned_trials,
                            cell=spec.cell,
                            created_by=spec.operator,
                            created_at=now,
                        )
                    )
                return Session(sid, spec, now), True
            except IntegrityError:
                continue  # another process created it first: compare identities on the next pass
        raise StoreError(f"config: could not create or read the session {spec.config!r}")

    def session(self, config: str) -> Session | None:
        with self._read() as conn:
            r = conn.execute(select(sessions).where(sessions.c.config == config)).first()
        return None if r is None else session_from_row(r)

    def sessions(self) -> list[Session]:
        with self._read() as conn:
            rows = conn.execute(select(sessions).order_by(sessions.c.created_at, sessions.c.config)).all()
        return [session_from_row(r) for r in rows]

    def require_session(self, config: str) -> Session:
        s = self.session(config)
        if s is None:
            known = ", ".join(sorted(x.spec.config for x in self.sessions())) or "none yet"
            raise StoreError(
                f"config: no session for {config!r} in {self.where} (known: {known}); "
                f"start one with python -m real_robot session start config={config} checkpoint=..."
            )
        return s

    # trials -----------------------------------------------------------------------------------------

    def log_trial(self, record: TrialRecord, supersede: bool = False) -> WriteResult:
        """Store ``record`` under the rules in the module docstring."""
        for _ in range(5):
            try:
                return self._log_once(record, supersede)
            except IntegrityError:
                continue  # lost a race for the same revision (PostgreSQL): re-read and decide again
        raise StoreError(
            f"trial: could not store trial {record.trial} of {record.config!r} (write contention)"
        )

    def _log_once(self, record: TrialRecord, supersede: bool) -> WriteResult:
        digest = record.content_hash()
        with self.engine.begin() as conn:
            srow = conn.execute(
                select(sessions.c.session_id, sessions.c.planned_trials)
                .where(sessions.c.config == record.config)
                .with_for_update()
            ).first()
            if srow is None:
                known = ", ".join(
                    conn.execute(select(sessions.c.config).order_by(sessions.c.config)).scalars()
                )
                known = known or "none yet"
                raise StoreError(
                    f"config: no session for {record.config!r} (known: {known}); start one with "
                    f"python -m real_robot session start config={record.config} checkpoint=..."
                )
            check_in_session(record, int(srow.planned_trials))
            history = self._history(conn, srow.session_id, record.config, record.trial)
            if history:
                current = history[-1]
                if current.content_hash == digest:
                    return WriteResult("unchanged", current.stored)
                if not supersede:
                    earlier = [h for h in history if h.content_hash == digest]
                    if earlier:  # a late retry of a write that has since been corrected
                        return WriteResult("unchanged", earlier[0].stored)
                    c = current.stored.record
                    raise TrialConflict(
                        f"trial: trial {record.trial} of {record.config!r} already has outcome={c.outcome} "
                        f"(logged {current.stored.logged_at} by {c.operator}); "
                        "pass supersede=true to correct it"
                    )
            stored = StoredTrial(
                record=record,
                record_id=uuid.uuid4().hex,
                revision=history[-1].stored.revision + 1 if history else 0,
                supersedes=history[-1].stored.record_id if history else None,
                logged_at=times.utc_now(),
                logged_from=_writer_id(),
            )
            conn.execute(trials.insert().values(**trial_row(srow.session_id, stored, digest)))
        return WriteResult("superseded" if history else "inserted", stored)

    def _history(self, conn: Connection, session_id: str, config: str, trial: int) -> list[HistoryRow]:
        rows = conn.execute(
            select(trials)
            .where(trials.c.session_id == session_id, trials.c.trial_index == trial)
            .order_by(trials.c.revision)
        ).all()
        return [HistoryRow(stored_from_row(r, config), r.content_hash) for r in rows]

    def history(self, config: str, trial: int) -> list[StoredTrial]:
        """Every revision of one trial, oldest first."""
        s = self.require_session(config)
        with self._read() as conn:
            return [h.stored for h in self._history(conn, s.session_id, config, trial)]

    def all_trials(self, config: str | None = None) -> list[StoredTrial]:
        """Every revision of every trial (of one configuration if given), by config, trial, revision."""
        q = select(trials, sessions.c.config).join(sessions, sessions.c.session_id == trials.c.session_id)
        if config is not None:
            q = q.where(sessions.c.config == config)
        q = q.order_by(sessions.c.config, trials.c.trial_index, trials.c.revision)
        with self._read() as conn:
            return [stored_from_row(r, r.config) for r in conn.execute(q).all()]

    def current_trials(self, config: str | None = None) -> list[StoredTrial]:
        """The current (highest-revision) record of every logged trial."""
        latest: dict[tuple[str, int], StoredTrial] = {}
        for t in self.all_trials(config):
            latest[(t.record.config, t.record.trial)] = t
        return list(latest.values())

    def logged(self, configs: Iterable[str] | None = None) -> set[tuple[str, int]]:
        """The (config, trial) pairs that have at least one record."""
        q = (
            select(sessions.c.config, trials.c.trial_index)
            .join(sessions, sessions.c.session_id == trials.c.session_id)
            .distinct()
        )
        if configs is not None:
            q = q.where(sessions.c.config.in_(list(configs)))
        with self._read() as conn:
            return {(r.config, int(r.trial_index)) for r in conn.execute(q).all()}

    def next_trial(self, config: str) -> int | None:
        """The lowest trial index without a record; None when every planned trial is logged."""
        s = self.require_session(config)
        done = {i for c, i in self.logged([config])}
        return next((i for i in range(s.spec.planned_trials) if i not in done), None)

    def count_records(self) -> int:
        with self._read() as conn:
            return int(conn.execute(select(func.count()).select_from(trials)).scalar())

    # plans ------------------------------------------------------------------------------------------

    def create_plan(self, name: str, configs: list[str], seed: int, blind: bool) -> tuple[Plan, bool]:
        """Create an interleaved plan over existing sessions; an identical plan is returned as is."""
        try:
            check_name("name", name)
        except RecordError as e:
            raise StoreError(str(e)) from None
        for c in configs:
            self.require_session(c)
        if len(set(configs)) != len(configs) or len(configs) < 1:
            raise StoreError(f"configs: {configs} must name one or more distinct configurations")
        existing = self.plan(name)
        if existing is None:
            now = times.utc_now()
            try:
                with self.engine.begin() as conn:
                    conn.execute(
                        plans.insert().values(
                            name=name, configs=json.dumps(configs), seed=seed, blind=blind, created_at=now
                        )
                    )
                return Plan(name, tuple(configs), seed, blind, now), True
            except IntegrityError:
                existing = self.plan(name)
        assert existing is not None
        if (list(existing.configs), existing.seed, existing.blind) != (configs, seed, blind):
            raise StoreError(
                f"name: plan {name!r} exists with configs={','.join(existing.configs)} seed={existing.seed} "
                f"blind={str(existing.blind).lower()}; resume it with python -m real_robot session resume "
                f"plan={name} or choose another name="
            )
        return existing, False

    def plan(self, name: str) -> Plan | None:
        with self._read() as conn:
            r = conn.execute(select(plans).where(plans.c.name == name)).first()
        return None if r is None else plan_from_row(r)

    def plans(self) -> list[Plan]:
        with self._read() as conn:
            return [plan_from_row(r) for r in conn.execute(select(plans).order_by(plans.c.created_at)).all()]
