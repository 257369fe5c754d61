"""Timestamps of the trial log: ISO-8601 UTC strings with microseconds and a ``Z`` suffix.

Every time stored or exported is such a string (``2025-03-01T09:12:44.120000Z``). At the edge a caller
may also give float epoch seconds or an ISO string with another offset; both are converted to UTC.
"""

from __future__ import annotations

import math
import time
from datetime import UTC, datetime

from ars.common.errors import ArsError


class TimeError(ArsError, ValueError):
    pass


def from_epoch(seconds: float) -> str:
    """Float epoch seconds -> canonical ISO-8601 UTC string."""
    return datetime.fromtimestamp(seconds, tz=UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def utc_now() -> str:
    """The current wall-clock time as a canonical ISO-8601 UTC string."""
    return from_epoch(time.time())


def normalize(value: str | float | int) -> str:
    """ISO-8601 string (with an offset or ``Z``) or epoch seconds -> canonical ISO-8601 UTC string.

    Raises TimeError for a string without an offset: a local time would be ambiguous across cells.
    """
    if isinstance(value, bool):
        raise TimeError(f"{value!r} is not a time")
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise TimeError(f"{value!r} is not a finite epoch time")
        return from_epoch(float(value))
    text = str(value).strip()
    try:
        return from_epoch(float(text))
    except ValueError:
        pass
    try:
        dt = datetime.fromisoformat(text.replace("Z", "+00:00").replace("z", "+00:00"))
    except ValueError:
        raise TimeError(f"{text!r} is not ISO-8601 (e.g. 2025-03-01T09:12:44Z) or epoch seconds") from None
    if dt.tzinfo is None:
        raise TimeError(f"{text!r} has no UTC offset; append Z for UTC")
    return dt.astimezone(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def to_epoch(iso: str) -> float:
    """Canonical (or any offset-carrying) ISO-8601 string -> float epoch seconds."""
    return datetime.fromisoformat(iso.replace("Z", "+00:00")).timestamp()
