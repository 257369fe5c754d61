"""Telemetry from a JSON-lines file: a replay of a recorded trial (tests, re-analysis) or a live file that
another process appends to while the trial runs (``follow=True``, e.g. the policy runner of the cell).

One object per line: ``{"t": 0.02, "torque_nm": 0.41, "rotating": true, "screw": 0}`` (``screw``
optional). A line ``{"end": true}`` ends a followed file. A path may contain ``{config}`` and
``{trial}`` fields (``telemetry/{config}/trial_{trial:04d}.jsonl``) so each trial reads its own file.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from ars.common.errors import ArsError
from real_robot.telemetry.sample import TelemetrySample


class TelemetryFormatError(ArsError, ValueError):
    """A bad telemetry source or sample; the message names the argument, file or line and the fix."""


def parse_line(line: str, where: str) -> TelemetrySample | None:
    """One JSON line -> sample; None for the end marker. Raises TelemetryFormatError naming the line."""
    try:
        d = json.loads(line)
        if d.get("end"):
            return None
        screw = d.get("screw")
        return TelemetrySample(
            t=float(d["t"]),
            torque_nm=float(d["torque_nm"]),
            rotating=bool(d["rotating"]),
            screw=None if screw is None else int(screw),
        )
    except (ValueError, KeyError, TypeError, AttributeError) as e:
        raise TelemetryFormatError(
            f'{where}: not a telemetry sample ({e!r}); expected {{"t", "torque_nm", "rotating"[, "screw"]}}'
        ) from None


class FileSource:
    """Samples of one file. ``speed`` > 0 paces a replay in real time (1.0) or faster; 0 reads at once.
    With ``follow`` the source waits for new lines until the end marker or ``stop()``. A stop never drops
    lines already in the file: they are read (unpaced) before ``samples()`` ends."""

    def __init__(self, path: Path, follow: bool = False, speed: float = 0.0, poll_s: float = 0.05):
        self.path = Path(path)
        self.follow = follow
        self.speed = speed
        self.poll_s = poll_s
        self._stop = threading.Event()

    def stop(self) -> None:
        self._stop.set()

    def samples(self) -> Iterator[TelemetrySample]:
        while self.follow and not self.path.exists():
            if self._stop.wait(self.poll_s):
                return
        t0_wall = time.monotonic()
        t0: float | None = None
        with self.path.open("r", encoding="utf-8") as f:
            lineno, pending = 0, ""
            while True:
                chunk = f.readline()
                if not chunk:
                    if not self.follow or self._stop.is_set():
                        break  # stopped: what was written before the stop has been read
                    self._stop.wait(self.poll_s)
                    continue
                pending += chunk
                if not pending.endswith("\n") and self.follow:
                    continue  # the writer is mid-line
                line, pending = pending.strip(), ""
                lineno += 1
                if not line:
                    continue
                s = parse_line(line, f"{self.path}:{lineno}")
                if s is None:
                    return
                if self.speed > 0 and not self._stop.is_set():
                    t0 = s.t if t0 is None else t0
                    delay = (s.t - t0) / self.speed - (time.monotonic() - t0_wall)
                    if delay > 0:
                        self._stop.wait(delay)  # a stop ends the pacing, not the reading
                yield s


class FileFeed:
    """One FileSource per trial from a path template."""

    def __init__(self, template: str, follow: bool, speed: float = 0.0):
        self.template = template
        self.follow = follow
        self.speed = speed

    def path_for(self, config: str, trial: int) -> Path:
        return Path(self.template.format(config=config, trial=trial))

    def for_trial(self, config: str, trial: int) -> FileSource | None:
        path = self.path_for(config, trial)
        if not self.follow and not path.exists():
            return None
        return FileSource(path, follow=self.follow, speed=self.speed)

    def close(self) -> None:
        pass
