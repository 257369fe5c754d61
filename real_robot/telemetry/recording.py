"""A Rerun recording (.rrd) per trial: torque, rotation state, per-screw rotation time, camera frames and
the monitor's events on a ``trial_time`` timeline (seconds since the trial started).

The file is written beside its final name and renamed when the trial ends, so a crash leaves no
truncated recording under the name the trial record points to.
"""

from __future__ import annotations

import os
from pathlib import Path

from real_robot.telemetry.sample import TelemetrySample


class TrialRecording:
    def __init__(self, path: Path, config: str, trial: int, image_every: int = 5):
        import rerun as rr

        self._rr = rr
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self.rec = rr.RecordingStream("ars_real_robot", recording_id=f"{config}-trial-{trial}")
        self.rec.save(str(self._tmp))
        self.image_every = max(1, image_every)
        self._n = 0

    def log(self, s: TelemetrySample, screw: int | None, screw_rotation_s: float | None) -> None:
        rr, rec = self._rr, self.rec
        rec.set_time("trial_time", duration=s.t)
        rec.set_time("frame", sequence=self._n)
        rec.log("telemetry/torque_nm", rr.Scalars(float(s.torque_nm)))
        rec.log("telemetry/rotating", rr.Scalars(1.0 if s.rotating else 0.0))
        if screw is not None and screw_rotation_s is not None:
            rec.log(f"telemetry/rotation_s/screw_{screw}", rr.Scalars(float(screw_rotation_s)))
        if s.images and self._n % self.image_every == 0:
            for name, frame in s.images.items():
                rec.log(f"camera/{name}", rr.Image(frame))
        self._n += 1

    def event(self, text: str, t: float | None = None, level: str = "INFO") -> None:
        if t is not None:
            self.rec.set_time("trial_time", duration=t)
        self.rec.log("events", self._rr.TextLog(text, level=level))

    def close(self) -> Path:
        self.rec.flush()
        self.rec.disconnect()
        os.replace(self._tmp, self.path)
        return self.path

    def discard(self) -> None:
        self.rec.disconnect()
        self._tmp.unlink(missing_ok=True)
