"""The YAML files the telemetry takes (``limits=PATH``, ``telemetry=lerobot:SETTINGS.yaml``): a malformed
file is a LimitsError / TelemetryFormatError naming the argument, the key and the value, checked before a
robot is built; ``python -m real_robot session start`` prints it as ``error:`` with exit status 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from rr_helpers import REPO, run_cli

from real_robot.telemetry import LimitsError, TelemetryFormatError, load_limits, open_feed

LAYOUT = r"\{tasks: \{<task>: \{max_rotation_s: S, max_torque_nm: NM, \.\.\.\}\}\}"
TASK = "screw_fastening"


def limits_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "limits.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "tasks: [\n",
            r": not valid YAML \(line 2, column 1: expected the node content, .*\); fix the syntax",
        ),
        ("- 1\n", f": expected {LAYOUT}, got list"),
        ("tasks: [screw_fastening]\n", f": tasks: must map each task name to its limits, {LAYOUT}; got list"),
        ("tasks:\n  screw_fastening: 5\n", r": tasks.screw_fastening must be a mapping of limits, got 5"),
        (
            "tasks:\n  screw_fastening: {max_rotation_s: fast, max_torque_nm: 3}\n",
            r", task screw_fastening: limits.max_rotation_s='fast' must be a positive number",
        ),
        (
            "tasks:\n  screw_fastening: {max_rotation_s: 1, max_torque_nm: 3, max_trial_s: true}\n",
            r", task screw_fastening: limits.max_trial_s=True must be a positive number or null",
        ),
        (
            "tasks:\n  screw_fastening: {max_rotation_s: 1, max_torque_nm: 3, 5: 1}\n",
            r", task screw_fastening: unknown limit\(s\) \['5'\]; known: max_rotation_s",
        ),
        ("", r" has no limits for task 'screw_fastening'; it has: none"),
    ],
)
def test_a_malformed_limits_file_names_the_file_and_the_value(tmp_path, text, message):
    path = limits_file(tmp_path, text)
    with pytest.raises(LimitsError, match=f"^limits={path}{message}"):
        load_limits(path, TASK)


def test_unreadable_limits_files_are_named(tmp_path):
    with pytest.raises(LimitsError, match=f"^limits={tmp_path}: is not a file$"):
        load_limits(tmp_path, TASK)
    with pytest.raises(LimitsError, match=r"^limits=.*nope.yaml: no such file$"):
        load_limits(tmp_path / "nope.yaml", TASK)
    path = tmp_path / "limits.yaml"
    path.write_bytes(b"\xff\xfe")
    with pytest.raises(LimitsError, match=r": cannot be read \('utf-8' codec .*\); give a UTF-8 YAML file"):
        load_limits(path, TASK)


def settings_file(tmp_path: Path, text: str) -> str:
    path = tmp_path / "lerobot.yaml"
    path.write_text(text)
    return f"lerobot:{path}"


KEYS = "torque_key: screwdriver.torque\nrotating_key: screwdriver.vel\n"
ROBOT = "robot: {type: so101_follower, port: /dev/ttyACM0}\n"


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "robot: {type: x\n",
            r": not valid YAML \(line 2, column 1: expected ',' or '\}', .*\); fix the syntax",
        ),
        (
            "- 1\n",
            r": expected a mapping of settings \(robot, torque_key, .*\), got list; see configs/real_robot",
        ),
        ("", r": expected a mapping of settings .*, got nothing"),
        (
            KEYS,
            r": missing key robot \(a LeRobot robot config, a mapping with a type: such as so101_follower\)",
        ),
        ("robot: {port: x}\n" + KEYS, r": robot=\{'port': 'x'\} must be a LeRobot robot config"),
        (ROBOT + "rotating_key: r\n", r": missing key torque_key \(an observation key, a non-empty string\)"),
        (ROBOT + KEYS + "torque_key: 5\n", r": torque_key=5 must be an observation key, a non-empty string"),
        (ROBOT + KEYS + "hz: -1\n", r": hz=-1 must be a positive number$"),
        (ROBOT + KEYS + "hz: fast\n", r": hz='fast' must be a positive number$"),
        (ROBOT + KEYS + "rotating_above: -0.5\n", r": rotating_above=-0.5 must be a number >= 0$"),
        (ROBOT + KEYS + "images: maybe\n", r": images='maybe' must be true or false$"),
        (
            ROBOT + KEYS + "screw_key: 3\n",
            r": screw_key=3 must be an observation key, a non-empty string, or null",
        ),
        (
            ROBOT + KEYS + "hertz: 30\n",
            r": unknown key\(s\) \['hertz'\]; known: robot, torque_key, rotating_key",
        ),
    ],
)
def test_a_malformed_lerobot_settings_file_is_named_before_any_robot_is_built(tmp_path, text, message):
    spec = settings_file(tmp_path, text)  # a robot would need lerobot and hardware: none is reached
    with pytest.raises(TelemetryFormatError, match=f"^telemetry={spec}{message}"):
        open_feed(spec)


def test_a_missing_settings_file_is_named(tmp_path):
    with pytest.raises(TelemetryFormatError, match=r"^telemetry=lerobot:.*nope.yaml: no such file$"):
        open_feed(f"lerobot:{tmp_path / 'nope.yaml'}")


def test_the_shipped_files_pass_the_checks():
    import yaml

    from real_robot.telemetry.lerobot_source import check_settings

    path = REPO / "configs/real_robot/telemetry_lerobot.yaml"
    check_settings(yaml.safe_load(path.read_text()), f"telemetry=lerobot:{path}")
    assert load_limits(REPO / "configs/real_robot/limits.yaml", TASK).max_rotation_s == 8.0


@pytest.mark.slow  # imports lerobot's robot configs (~6 s)
def test_a_bad_robot_field_is_named_without_connecting(tmp_path):
    spec = settings_file(tmp_path, "robot: {type: so101_follower, port: /dev/null, bogus: 1}\n" + KEYS)
    with pytest.raises(TelemetryFormatError) as err:
        open_feed(spec)
    assert str(err.value) == (
        f"telemetry={spec}: robot: The fields `bogus` are not valid for SOFollowerRobotConfig "
        "(robot: takes the fields of lerobot-record --robot.*)"
    )


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["telemetry=replay:{tmp}/t.jsonl", "limits={bad}"],
            "error: limits={bad}: not valid YAML (line 2, column 1: expected the node content",
        ),
        (["telemetry=lerobot:{bad}"], "error: telemetry=lerobot:{bad}: not valid YAML (line 2, column 1: "),
    ],
)
def test_session_start_prints_the_yaml_error_and_exits_2(tmp_path, args, message):
    bad = tmp_path / "bad.yaml"
    bad.write_text("tasks: [\n")
    argv = ["session", "start", "config=ars_ref", f"db={tmp_path / 'cell.db'}", "run=true"]
    proc = run_cli(*argv, *(a.format(tmp=tmp_path, bad=bad) for a in args))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith(message.format(bad=bad))
    assert not (tmp_path / "cell.db").exists(), "nothing is written to the store before the check"
