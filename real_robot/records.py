"""Trial and session records of a real-robot evaluation, validated where they are made (no I/O).

A *session* is one configuration (e.g. ``ars_ref``) at one checkpoint and training seed, with a planned
number of complete-task trials (200 in the paper, `app:realrobot-details`); trial indices run
``0 .. planned - 1``. A *trial record* is the verdict on one trial. Records are never edited: a
correction is a new record for the same trial that supersedes the previous one (see ``store.py``).

Times are ISO-8601 UTC strings (``times.py``); durations are seconds.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from ars.common.errors import ArsError
from real_robot import times

OUTCOMES = ("success", "failure", "timeout", "aborted")
# Who decided the outcome: the human evaluator, or the telemetry monitor (which can only time a trial out).
DECIDERS = ("operator", "telemetry")
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+@-]{0,63}$")
MAX_TEXT = 2000
MAX_PLANNED = 100_000


class RecordError(ArsError, ValueError):
    """An invalid field; ``str(e)`` is ``"<field>: <problem and fix>"``."""

    def __init__(self, field_name: str, problem: str):
        self.field = field_name
        super().__init__(f"{field_name}: {problem}")


def check_name(field_name: str, value: str) -> str:
    if not isinstance(value, str) or not NAME_RE.match(value):
        raise RecordError(
            field_name,
            f"{value!r} is not a valid name; use 1-64 letters, digits or _.+@- (first a letter or digit)",
        )
    return value


def _text(field_name: str, value: str | None, required: bool = False) -> str | None:
    if value is None or (isinstance(value, str) and not value.strip()):
        if required:
            raise RecordError(field_name, "is empty; give a value")
        return None
    if not isinstance(value, str):
        raise RecordError(field_name, f"{value!r} is not text")
    value = value.strip()
    if len(value) > MAX_TEXT:
        raise RecordError(field_name, f"is {len(value)} characters; keep it under {MAX_TEXT}")
    return value


def _time(field_name: str, value: str | float | None) -> str | None:
    if value is None or value == "":
        return None
    try:
        return times.normalize(value)
    except times.TimeError as e:
        raise RecordError(field_name, str(e)) from None


def check_telemetry(value: Any, path: str = "telemetry") -> Any:
    """JSON-like telemetry summary: finite numbers, string keys; every key ending in ``_s`` is a duration
    in seconds and must be >= 0. Returns a plain (dict/list) copy."""
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise RecordError(path, f"key {k!r} is not a string")
            sub = f"{path}.{k}"
            v = check_telemetry(v, sub)
            if k.endswith("_s") and v is not None:
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise RecordError(sub, f"{v!r} is not a duration in seconds")
                if v < 0:
                    raise RecordError(sub, f"negative duration {v} s; durations are >= 0")
            out[k] = v
        return out
    if isinstance(value, list | tuple):
        return [check_telemetry(v, f"{path}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, float) and not math.isfinite(value):
        raise RecordError(path, f"{value!r} is not a finite number")
    if value is None or isinstance(value, str | bool | int | float):
        return value
    if hasattr(value, "item"):  # numpy scalars from a telemetry source
        return check_telemetry(value.item(), path)
    raise RecordError(path, f"{type(value).__name__} is not JSON-like (number, text, list or mapping)")


@dataclass(frozen=True)
class SessionSpec:
    """What a session evaluates. ``checkpoint_step`` is None when unknown; ``label`` is the display name
    used in tables (defaults to ``config``)."""

    config: str
    checkpoint: str
    seed: int
    checkpoint_step: int | None = None
    task: str = "screw_fastening"
    planned_trials: int = 200
    label: str | None = None
    cell: str = "cell"
    operator: str = "operator"

    def __post_init__(self) -> None:
        check_name("config", self.config)
        check_name("task", self.task)
        check_name("cell", self.cell)
        _text("checkpoint", self.checkpoint, required=True)
        _text("operator", self.operator, required=True)
        object.__setattr__(self, "label", _text("label", self.label))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise RecordError("seed", f"{self.seed!r} is not an integer")
        if self.checkpoint_step is not None and (
            isinstance(self.checkpoint_step, bool)
            or not isinstance(self.checkpoint_step, int)
            or self.checkpoint_step < 0
        ):
            raise RecordError("step", f"{self.checkpoint_step!r} is not a gradient step >= 0")
        if (
            isinstance(self.planned_trials, bool)
            or not isinstance(self.planned_trials, int)
            or not 1 <= self.planned_trials <= MAX_PLANNED
        ):
            raise RecordError("trials", f"{self.planned_trials!r} is not a trial count in 1..{MAX_PLANNED}")

    def identity(self) -> dict[str, Any]:
        """The fields that must match for a second ``session start`` to resume the same session."""
        return {
            "checkpoint": self.checkpoint,
            "step": self.checkpoint_step,
            "seed": self.seed,
            "task": self.task,
            "trials": self.planned_trials,
        }

    @property
    def display(self) -> str:
        return self.label or self.config


@dataclass(frozen=True)
class TrialRecord:
    """The verdict on trial ``trial`` (0-based) of configuration ``config``.

    ``reason`` says why a trial failed, timed out or was aborted; ``note`` is free text. ``video`` points
    at any recorded video (path or URI) and ``recording`` at the trial's Rerun file. ``telemetry`` is the
    monitor's summary (screw task: rotation time and peak torque per screw, see telemetry/screw_monitor.py).
    """

    config: str
    trial: int
    outcome: str
    operator: str
    decided_by: str = "operator"
    reason: str | None = None
    note: str | None = None
    start_time: str | float | None = None
    end_time: str | float | None = None
    video: str | None = None
    recording: str | None = None
    telemetry: Mapping[str, Any] | None = field(default=None)

    def __post_init__(self) -> None:
        check_name("config", self.config)
        if isinstance(self.trial, bool) or not isinstance(self.trial, int):
            raise RecordError("trial", f"{self.trial!r} is not an integer trial index")
        if self.trial < 0:
            raise RecordError("trial", f"{self.trial} is negative; trial indices start at 0")
        if self.outcome not in OUTCOMES:
            raise RecordError("outcome", f"{self.outcome!r} is unknown; choose one of: {', '.join(OUTCOMES)}")
        if self.decided_by not in DECIDERS:
            raise RecordError(
                "decided_by", f"{self.decided_by!r} is unknown; choose one of: {', '.join(DECIDERS)}"
            )
        if self.decided_by == "telemetry" and self.outcome != "timeout":
            raise RecordError(
                "outcome",
                f"telemetry can only mark a timeout, not {self.outcome}; success and failure need the "
                "human evaluator's verdict",
            )
        set_ = object.__setattr__
        set_(self, "operator", _text("operator", self.operator, required=True))
        set_(self, "reason", _text("reason", self.reason))
        set_(self, "note", _text("note", self.note))
        set_(self, "video", _text("video", self.video))
        set_(self, "recording", _text("recording", self.recording))
        if self.outcome == "success" and self.reason is not None:
            raise RecordError("reason", "a successful trial has no failure reason; put remarks in note=")
        set_(self, "start_time", _time("start_time", self.start_time))
        set_(self, "end_time", _time("end_time", self.end_time))
        d = self.duration_s
        if d is not None and d < 0:
            raise RecordError(
                "end_time",
                f"{self.end_time} is {-d:.3f} s before start_time {self.start_time} (negative duration)",
            )
        if self.telemetry is not None:
            set_(self, "telemetry", check_telemetry(self.telemetry))

    @property
    def duration_s(self) -> float | None:
        if self.start_time is None or self.end_time is None:
            return None
        return times.to_epoch(self.end_time) - times.to_epoch(self.start_time)

    def content(self) -> dict[str, Any]:
        return asdict(self)

    def content_hash(self) -> str:
        """SHA-256 of the canonical JSON of every field: equal hashes mean a retried identical write."""
        blob = json.dumps(self.content(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(blob.encode()).hexdigest()


def check_in_session(record: TrialRecord, planned_trials: int) -> None:
    """Refuse a trial index outside the session's planned count."""
    if record.trial >= planned_trials:
        raise RecordError(
            "trial",
            f"{record.trial} is beyond the planned count of {record.config!r} ({planned_trials} trials, "
            f"indices 0..{planned_trials - 1})",
        )
