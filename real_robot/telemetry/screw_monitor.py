"""Timeout detection and per-screw summaries for the screw-fastening task (pure).

The cell monitors end-effector rotation time and torque (`app:realrobot-details`): a trial times out
when one screw has been turned for longer than ``max_rotation_s`` or the torque magnitude passes
``max_torque_nm`` (optionally also when the trial runs past ``max_trial_s``). Limits are strict: a value
equal to its limit is fine. Rotation time is integrated between consecutive samples: the interval
``[t_i, t_{i+1})`` counts for screw ``s_i`` when sample ``i`` reports rotation.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

from ars.common.errors import ArsError
from real_robot.telemetry.sample import TelemetrySample


class LimitsError(ArsError, ValueError):
    """Bad telemetry limits; the message names the file or key, the value and what is accepted."""


@dataclass(frozen=True)
class ScrewLimits:
    max_rotation_s: float  # per screw, seconds
    max_torque_nm: float  # torque magnitude, N·m
    max_trial_s: float | None = None  # whole trial, seconds; None = no limit
    n_screws: int = 3
    screw_gap_s: float = 0.5  # pause in rotation that starts the next screw (sources without a screw index)

    def __post_init__(self) -> None:
        for name in ("max_rotation_s", "max_torque_nm", "screw_gap_s"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
                raise LimitsError(f"limits.{name}={v!r} must be a positive number")
        trial = self.max_trial_s
        if trial is not None and (
            isinstance(trial, bool) or not (isinstance(trial, int | float) and trial > 0)
        ):
            raise LimitsError(f"limits.max_trial_s={self.max_trial_s!r} must be a positive number or null")
        if isinstance(self.n_screws, bool) or not isinstance(self.n_screws, int) or self.n_screws < 1:
            raise LimitsError(f"limits.n_screws={self.n_screws!r} must be a positive integer")

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> ScrewLimits:
        known = set(cls.__dataclass_fields__)
        unknown = sorted(str(k) for k in d if k not in known)
        if unknown:
            raise LimitsError(f"unknown limit(s) {unknown}; known: {', '.join(sorted(known))}")
        missing = {"max_rotation_s", "max_torque_nm"} - set(d)
        if missing:
            raise LimitsError(f"missing limit(s) {sorted(missing)}")
        return cls(**d)


@dataclass
class _Screw:
    rotation_s: float = 0.0
    peak_torque_nm: float = 0.0


class ScrewMonitor:
    """Feed samples in time order with ``update``; the first limit passed is kept as ``timeout``."""

    def __init__(self, limits: ScrewLimits):
        self.limits = limits
        self.timeout: str | None = None
        self._screws: dict[int, _Screw] = {}
        self._prev: TelemetrySample | None = None
        self._prev_screw: int | None = None
        self._inferred = -1  # last inferred screw index
        self._last_rotation_t: float | None = None
        self._peak = 0.0
        self._start: float | None = None
        self.samples = 0
        self.out_of_order = 0

    def _screw_of(self, s: TelemetrySample) -> int | None:
        if s.screw is not None:
            return s.screw
        if not s.rotating:
            return self._prev_screw if self._inferred >= 0 else None
        resumed = self._last_rotation_t is not None and s.t - self._last_rotation_t < self.limits.screw_gap_s
        if self._inferred < 0 or not resumed:
            self._inferred += 1
        return self._inferred

    def update(self, s: TelemetrySample) -> str | None:
        """Account one sample; returns the timeout reason when this sample makes the trial time out."""
        if self._prev is not None and s.t < self._prev.t:
            self.out_of_order += 1
            return None
        self.samples += 1
        if self._start is None:
            self._start = s.t
        if self._prev is not None and self._prev.rotating and self._prev_screw is not None:
            self._screws.setdefault(self._prev_screw, _Screw()).rotation_s += s.t - self._prev.t
        screw = self._screw_of(s)
        torque = abs(float(s.torque_nm))
        self._peak = max(self._peak, torque)
        if screw is not None:
            rec = self._screws.setdefault(screw, _Screw())
            rec.peak_torque_nm = max(rec.peak_torque_nm, torque)
        if s.rotating:
            self._last_rotation_t = s.t
        self._prev, self._prev_screw = s, screw
        if self.timeout is None:
            self.timeout = self._check(s, screw, torque)
            return self.timeout
        return None

    def _check(self, s: TelemetrySample, screw: int | None, torque: float) -> str | None:
        lim = self.limits
        where = f"screw {screw}" if screw is not None else "no screw"
        for i, rec in sorted(self._screws.items()):
            if rec.rotation_s > lim.max_rotation_s:
                over = f"{rec.rotation_s:.2f} s > limit {lim.max_rotation_s:g} s"
                return f"screw {i} rotation {over} (t={s.t:.2f} s)"
        if torque > lim.max_torque_nm:
            return f"torque {torque:.2f} N·m > limit {lim.max_torque_nm:g} N·m ({where}, t={s.t:.2f} s)"
        if lim.max_trial_s is not None and self._start is not None and s.t - self._start > lim.max_trial_s:
            return f"trial time {s.t - self._start:.1f} s > limit {lim.max_trial_s:g} s"
        return None

    @property
    def current_screw(self) -> int | None:
        """The screw of the latest sample (given by the source or inferred)."""
        return self._prev_screw

    def rotation_s(self, screw: int) -> float:
        return self._screws.get(screw, _Screw()).rotation_s

    def summary(self) -> dict[str, Any]:
        """JSON-ready: per screw rotation time (s) and peak torque (N·m), the trial's peak and the timeout."""
        screws = [{"screw": i, **asdict(r)} for i, r in sorted(self._screws.items())]
        duration = 0.0 if self._prev is None or self._start is None else self._prev.t - self._start
        return {
            "screws": screws,
            "screws_seen": len(screws),
            "peak_torque_nm": self._peak,
            "total_rotation_s": sum(r["rotation_s"] for r in screws),
            "monitored_s": duration,
            "samples": self.samples,
            "timeout": self.timeout,
            "limits": asdict(self.limits),
        }
