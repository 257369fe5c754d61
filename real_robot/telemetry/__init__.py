"""Telemetry of a trial: sources (a LeRobot robot's observations, a live or replayed JSON-lines file),
timeout detection for the screw task, and a Rerun recording per trial.

``open_feed("replay:PATH" | "file:PATH" | "lerobot:SETTINGS.yaml")`` picks a source kind by name.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import yaml

from real_robot.telemetry.file_source import FileFeed, TelemetryFormatError
from real_robot.telemetry.sample import TelemetryFeed, TelemetrySample, TelemetrySource
from real_robot.telemetry.screw_monitor import LimitsError, ScrewLimits, ScrewMonitor

__all__ = [
    "FEEDS",
    "LimitsError",
    "ScrewLimits",
    "ScrewMonitor",
    "TelemetryFeed",
    "TelemetryFormatError",
    "TelemetrySample",
    "TelemetrySource",
    "load_limits",
    "open_feed",
]


def _lerobot(arg: str) -> TelemetryFeed:
    from real_robot.telemetry.lerobot_source import LeRobotFeed

    path = Path(arg)
    if not path.is_file():
        raise TelemetryFormatError(f"telemetry=lerobot:{arg}: no such settings file")
    settings = yaml.safe_load(path.read_text()) or {}
    robot = settings.pop("robot", None)
    if not isinstance(robot, dict):
        raise TelemetryFormatError(f"telemetry=lerobot:{arg}: needs a robot: mapping with a type:")
    try:
        return LeRobotFeed(robot_config=robot, **settings)
    except TypeError as e:
        raise TelemetryFormatError(f"telemetry=lerobot:{arg}: {e}") from None


FEEDS: dict[str, Callable[[str], TelemetryFeed]] = {
    "replay": lambda arg: FileFeed(arg, follow=False),
    "file": lambda arg: FileFeed(arg, follow=True),
    "lerobot": _lerobot,
}


def open_feed(spec: str) -> TelemetryFeed | None:
    """``KIND:ARG`` -> feed; ``""`` or ``"none"`` -> None (no telemetry, no automatic timeouts)."""
    if spec in ("", "none"):
        return None
    kind, sep, arg = spec.partition(":")
    if kind not in FEEDS or not sep or not arg:
        raise TelemetryFormatError(
            f"telemetry={spec!r} is unknown; use none or KIND:ARG with KIND one of: {', '.join(FEEDS)}"
        )
    return FEEDS[kind](arg)


def load_limits(path: Path, task: str) -> ScrewLimits:
    """The limits of ``task`` from a YAML file ``{tasks: {<task>: {max_rotation_s: ..., ...}}}``."""
    try:
        data = yaml.safe_load(Path(path).read_text()) or {}
    except FileNotFoundError:
        raise LimitsError(f"limits={path}: no such file") from None
    tasks = data.get("tasks", {})
    if task not in tasks:
        raise LimitsError(
            f"limits={path} has no limits for task {task!r}; it has: {', '.join(tasks) or 'none'}"
        )
    return ScrewLimits.from_mapping(tasks[task])
