"""What a telemetry source yields, and the two small interfaces sources implement."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol


@dataclass(frozen=True)
class TelemetrySample:
    """One reading during a trial.

    ``t`` is seconds since the trial started (monotonic clock); ``torque_nm`` the end-effector (screwdriver)
    torque in N·m; ``rotating`` whether the end effector is turning a screw; ``screw`` the 0-based screw
    being fastened when the source knows it (else the monitor infers it from pauses in rotation);
    ``images`` camera frames (H×W×3 uint8 arrays) by camera name, when the source has them.
    """

    t: float
    torque_nm: float
    rotating: bool
    screw: int | None = None
    images: Mapping[str, Any] = field(default_factory=dict)


class TelemetrySource(Protocol):
    """The readings of one trial. ``samples()`` blocks while waiting for data and ends when the source is
    exhausted or ``stop()`` is called (from another thread)."""

    def samples(self) -> Iterator[TelemetrySample]: ...

    def stop(self) -> None: ...


class TelemetryFeed(Protocol):
    """A connection for the whole session (a robot, a folder of files) that makes one source per trial."""

    def for_trial(self, config: str, trial: int) -> TelemetrySource | None: ...

    def close(self) -> None: ...
