"""Telemetry from a LeRobot robot's observations (``robot.get_observation()`` -> dict).

Which observation keys carry torque, rotation and the screw index depends on the cell, so they are
named in the feed's settings (see ``configs/real_robot/telemetry_lerobot.yaml``). Camera frames
(any H×W×3 array in the observation) go into the trial's recording. lerobot is imported only when the
feed has to build the robot itself from a config mapping.
"""

from __future__ import annotations

import importlib
import pkgutil
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from ars.common.yaml_file import type_name
from real_robot.telemetry.file_source import TelemetryFormatError
from real_robot.telemetry.sample import TelemetrySample


def make_robot(robot_config: Mapping[str, Any]) -> Any:
    """Build and connect a LeRobot robot from ``{"type": "so101_follower", "port": ..., "cameras": ...}``."""
    import draccus
    import lerobot.robots as robots
    from lerobot.robots import RobotConfig, make_robot_from_config

    for m in pkgutil.iter_modules(robots.__path__):  # robot configs register themselves on import
        try:
            importlib.import_module(f"lerobot.robots.{m.name}")
        except Exception:  # noqa: BLE001 - a robot whose SDK is missing is simply not offered
            pass
    known = sorted(RobotConfig.get_known_choices())
    if robot_config.get("type") not in known:
        raise TelemetryFormatError(
            f"robot.type={robot_config.get('type')!r} is unknown; known: {', '.join(known)}"
        )
    try:
        config = draccus.decode(RobotConfig, dict(robot_config))
    except draccus.utils.ParsingError as e:
        raise TelemetryFormatError(
            f"robot: {' '.join(str(e).split())} (robot: takes the fields of lerobot-record --robot.*)"
        ) from None
    robot = make_robot_from_config(config)
    robot.connect()
    return robot


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _is_key(v: Any) -> bool:
    return isinstance(v, str) and bool(v.strip())


# key of the settings file -> (what it must be, required, check)
SETTINGS: dict[str, tuple[str, bool, Callable[[Any], bool]]] = {
    "robot": (
        "a LeRobot robot config, a mapping with a type: such as so101_follower",
        True,
        lambda v: isinstance(v, dict) and _is_key(v.get("type")),
    ),
    "torque_key": ("an observation key, a non-empty string", True, _is_key),
    "rotating_key": ("an observation key, a non-empty string", True, _is_key),
    "screw_key": (
        "an observation key, a non-empty string, or null",
        False,
        lambda v: v is None or _is_key(v),
    ),
    "rotating_above": ("a number >= 0", False, lambda v: _is_number(v) and v >= 0),
    "hz": ("a positive number", False, lambda v: _is_number(v) and v > 0),
    "images": ("true or false", False, lambda v: isinstance(v, bool)),
}


def check_settings(settings: Any, given: str) -> None:
    """Check a feed settings mapping (``configs/real_robot/telemetry_lerobot.yaml``) before any robot is
    built; raises TelemetryFormatError naming ``given`` (the argument), the key, the value and the fix."""
    if not isinstance(settings, dict):
        raise TelemetryFormatError(
            f"{given}: expected a mapping of settings ({', '.join(SETTINGS)}), got {type_name(settings)}; "
            "see configs/real_robot/telemetry_lerobot.yaml"
        )
    unknown = sorted(str(k) for k in settings if k not in SETTINGS)
    if unknown:
        raise TelemetryFormatError(f"{given}: unknown key(s) {unknown}; known: {', '.join(SETTINGS)}")
    for key, (what, required, ok) in SETTINGS.items():
        if key not in settings:
            if required:
                raise TelemetryFormatError(f"{given}: missing key {key} ({what})")
        elif not ok(settings[key]):
            raise TelemetryFormatError(f"{given}: {key}={settings[key]!r} must be {what}")


def _number(obs: Mapping[str, Any], key: str) -> float:
    if key not in obs:
        raise TelemetryFormatError(f"observation has no key {key!r}; it has: {', '.join(sorted(obs))}")
    return float(obs[key])


class LeRobotSource:
    def __init__(self, feed: LeRobotFeed):
        self.feed = feed
        self._stop = threading.Event()

    def stop(self) -> None:
        self._stop.set()

    def samples(self) -> Iterator[TelemetrySample]:
        f = self.feed
        period = 1.0 / f.hz
        t0 = time.monotonic()
        while not self._stop.is_set():
            tick = time.monotonic()
            obs = f.robot.get_observation()
            yield f.to_sample(obs, tick - t0)
            self._stop.wait(max(0.0, period - (time.monotonic() - tick)))


class LeRobotFeed:
    """Polls ``robot.get_observation()`` at ``hz`` during each trial.

    ``rotating_key`` may hold a boolean or a speed; a speed counts as rotating when its magnitude is above
    ``rotating_above``. Pass a connected ``robot`` (any object with ``get_observation()``), or a
    ``robot_config`` mapping for the feed to build, connect and later disconnect.
    """

    def __init__(
        self,
        torque_key: str,
        rotating_key: str,
        robot: Any = None,
        robot_config: Mapping[str, Any] | None = None,
        rotating_above: float = 0.0,
        screw_key: str | None = None,
        hz: float = 30.0,
        images: bool = True,
    ):
        if (robot is None) == (robot_config is None):
            raise ValueError("give exactly one of robot= (connected) or robot_config= (to build)")
        if not hz > 0:
            raise ValueError(f"hz={hz!r} must be positive")
        self._owns = robot is None
        self.robot = make_robot(robot_config) if robot is None else robot
        self.torque_key, self.rotating_key, self.screw_key = torque_key, rotating_key, screw_key
        self.rotating_above, self.hz, self.images = rotating_above, hz, images

    def to_sample(self, obs: Mapping[str, Any], t: float) -> TelemetrySample:
        rot = obs.get(self.rotating_key)
        if rot is None:
            raise TelemetryFormatError(
                f"observation has no key {self.rotating_key!r}; it has: {', '.join(sorted(obs))}"
            )
        rotating = bool(rot) if isinstance(rot, bool) else abs(float(rot)) > self.rotating_above
        screw = None if self.screw_key is None else int(_number(obs, self.screw_key))
        frames = (
            {k: v for k, v in obs.items() if getattr(v, "ndim", 0) == 3 and v.shape[-1] in (1, 3, 4)}
            if self.images
            else {}
        )
        return TelemetrySample(t, _number(obs, self.torque_key), rotating, screw, frames)

    def for_trial(self, config: str, trial: int) -> LeRobotSource:
        return LeRobotSource(self)

    def close(self) -> None:
        if self._owns:
            self.robot.disconnect()
