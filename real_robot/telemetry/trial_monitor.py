"""Runs one trial's telemetry in a background thread: feeds the screw monitor, records the trial, and
raises a flag the moment a limit is passed so the operator prompt can stop waiting for a verdict."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

from real_robot.telemetry.recording import TrialRecording
from real_robot.telemetry.sample import TelemetrySource
from real_robot.telemetry.screw_monitor import ScrewLimits, ScrewMonitor


class TrialMonitor:
    def __init__(
        self,
        source: TelemetrySource | None,
        limits: ScrewLimits | None,
        recording_path: Path | None = None,
        config: str = "",
        trial: int = 0,
    ):
        self.source = source
        if source is not None and limits is None:
            raise ValueError("a telemetry source needs limits to detect timeouts")
        self.monitor = ScrewMonitor(limits) if limits is not None else None
        self.recording = TrialRecording(recording_path, config, trial) if recording_path and source else None
        self.timed_out = threading.Event()
        self.error: str | None = None
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._run, name="telemetry", daemon=True)

    def start(self) -> TrialMonitor:
        if self.source is not None:
            self._thread.start()
        return self

    def _run(self) -> None:
        assert self.source is not None and self.monitor is not None
        try:
            for s in self.source.samples():
                with self._lock:
                    reason = self.monitor.update(s)
                    screw = self.monitor.current_screw
                    if self.recording is not None:
                        rot = None if screw is None else self.monitor.rotation_s(screw)
                        self.recording.log(s, screw, rot)
                        if reason:
                            self.recording.event(f"timeout: {reason}", level="WARN")
                if reason:
                    self.timed_out.set()
        except Exception as e:  # noqa: BLE001 - reported to the operator, the trial is still logged
            self.error = f"{type(e).__name__}: {e}"

    @property
    def timeout(self) -> str | None:
        if self.monitor is None:
            return None
        with self._lock:
            return self.monitor.timeout

    def stop(
        self, final_event: str | None = None, discard: bool = False
    ) -> tuple[dict[str, Any] | None, str | None]:
        """End the trial: stop the source, close the recording (or delete it with ``discard``, for a trial
        that is not logged). Returns (telemetry summary, recording path); both None when no source ran."""
        if self.source is None or self.monitor is None:
            return None, None
        self.source.stop()
        self._thread.join(timeout=10)
        with self._lock:
            summary = self.monitor.summary()
            if self.error:
                summary["error"] = self.error
            path = None
            if self.recording is not None and discard:
                self.recording.discard()
            elif self.recording is not None:
                if final_event:
                    self.recording.event(final_event)
                path = str(self.recording.close())
        return summary, path
