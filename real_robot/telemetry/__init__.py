"""Telemetry of a trial: sources (a LeRobot robot's observations, a live or replayed JSON-lines file),
timeout detection for the screw task, and a Rerun recording per trial.

``open_feed("replay:PATH" | "file:PATH" | "lerobot:SETTINGS.yaml")`` picks a source kind by name.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ars.common.yaml_file import read_yaml, type_name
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
    from real_robot.telemetry.lerobot_source import LeRobotFeed, check_settings

    given = f"telemetry=lerobot:{arg}"
    settings = read_yaml(Path(arg), TelemetryFormatError, given)
    check_settings(settings, given)  # before the robot is built and connected
    options = {k: v for k, v in settings.items() if k != "robot"}
    try:
        return LeRobotFeed(robot_config=settings["robot"], **options)
    except (TypeError, ValueError) as e:
        raise TelemetryFormatError(f"{given}: {e}") from None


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


LIMITS_LAYOUT = "{tasks: {<task>: {max_rotation_s: S, max_torque_nm: NM, ...}}}"


def load_limits(path: Path, task: str) -> ScrewLimits:
    """The limits of ``task`` from a YAML file ``{tasks: {<task>: {max_rotation_s: ..., ...}}}``; raises
    LimitsError naming the file, the task and the value (see ``configs/real_robot/limits.yaml``)."""
    given = f"limits={path}"
    data = read_yaml(Path(path), LimitsError, given)
    if data is not None and not isinstance(data, dict):
        raise LimitsError(f"{given}: expected {LIMITS_LAYOUT}, got {type_name(data)}")
    tasks = (data or {}).get("tasks") or {}
    if not isinstance(tasks, dict):
        raise LimitsError(
            f"{given}: tasks: must map each task name to its limits, {LIMITS_LAYOUT}; got {type_name(tasks)}"
        )
    if task not in tasks:
        raise LimitsError(
            f"{given} has no limits for task {task!r}; it has: {', '.join(map(str, tasks)) or 'none'}"
        )
    if not isinstance(tasks[task], dict):
        raise LimitsError(f"{given}: tasks.{task} must be a mapping of limits, got {tasks[task]!r}")
    try:
        return ScrewLimits.from_mapping(tasks[task])
    except LimitsError as e:
        raise LimitsError(f"{given}, task {task}: {e}") from None
