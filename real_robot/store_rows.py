"""Records as the trial store returns them, and their conversion to and from table rows."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Literal

from real_robot.records import SessionSpec, TrialRecord


@dataclass(frozen=True)
class Session:
    session_id: str
    spec: SessionSpec
    created_at: str


@dataclass(frozen=True)
class Plan:
    name: str
    configs: tuple[str, ...]
    seed: int
    blind: bool
    created_at: str


@dataclass(frozen=True)
class StoredTrial:
    """A trial record with what the store added: its id, revision (0 = first; n supersedes n - 1), the id
    it supersedes, when it was committed (store clock, ISO-8601 UTC) and by which writer (host:pid)."""

    record: TrialRecord
    record_id: str
    revision: int
    supersedes: str | None
    logged_at: str
    logged_from: str


@dataclass(frozen=True)
class WriteResult:
    """``unchanged``: an identical record was already stored (a retry); nothing was written."""

    status: Literal["inserted", "unchanged", "superseded"]
    stored: StoredTrial


@dataclass(frozen=True)
class HistoryRow:
    stored: StoredTrial
    content_hash: str


def plan_from_row(r: Any) -> Plan:
    return Plan(r.name, tuple(json.loads(r.configs)), int(r.seed), bool(r.blind), r.created_at)


def trial_row(session_id: str, s: StoredTrial, digest: str) -> dict[str, Any]:
    rec = s.record
    return dict(
        record_id=s.record_id,
        session_id=session_id,
        trial_index=rec.trial,
        revision=s.revision,
        supersedes=s.supersedes,
        outcome=rec.outcome,
        decided_by=rec.decided_by,
        reason=rec.reason,
        note=rec.note,
        operator=rec.operator,
        start_time=rec.start_time,
        end_time=rec.end_time,
        duration_s=rec.duration_s,
        video=rec.video,
        recording=rec.recording,
        telemetry=None if rec.telemetry is None else json.dumps(rec.telemetry, sort_keys=True),
        content_hash=digest,
        logged_at=s.logged_at,
        logged_from=s.logged_from,
    )


def stored_from_row(r: Any, config: str) -> StoredTrial:
    rec = TrialRecord(
        config=config,
        trial=int(r.trial_index),
        outcome=r.outcome,
        operator=r.operator,
        decided_by=r.decided_by,
        reason=r.reason,
        note=r.note,
        start_time=r.start_time,
        end_time=r.end_time,
        video=r.video,
        recording=r.recording,
        telemetry=None if r.telemetry is None else json.loads(r.telemetry),
    )
    return StoredTrial(rec, r.record_id, int(r.revision), r.supersedes, r.logged_at, r.logged_from)


def session_from_row(r: Any) -> Session:
    spec = SessionSpec(
        config=r.config,
        checkpoint=r.checkpoint,
        seed=int(r.seed),
        checkpoint_step=None if r.checkpoint_step is None else int(r.checkpoint_step),
        task=r.task,
        planned_trials=int(r.planned_trials),
        label=r.label,
        cell=r.cell,
        operator=r.created_by,
    )
    return Session(r.session_id, spec, r.created_at)
