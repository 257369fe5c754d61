"""Telemetry: screw monitor timeouts, file and LeRobot sources, per-trial Rerun recordings."""

from __future__ import annotations

import json
import sys
import threading

import numpy as np
import pytest
from rr_helpers import REPO

from real_robot.records import check_telemetry
from real_robot.telemetry import (
    LimitsError,
    ScrewLimits,
    ScrewMonitor,
    TelemetryFormatError,
    TelemetrySample,
    load_limits,
    open_feed,
)
from real_robot.telemetry.file_source import FileSource
from real_robot.telemetry.lerobot_source import LeRobotFeed
from real_robot.telemetry.trial_monitor import TrialMonitor

LIMITS = ScrewLimits(max_rotation_s=2.0, max_torque_nm=3.0)


def fasten(screws=3, turn_s=1.0, dt=0.1, torque=1.0, gap_s=1.0, with_index=True):
    """Samples of ``screws`` fastenings of ``turn_s`` seconds each, separated by ``gap_s`` of travel."""
    out, t = [], 0.0
    for s in range(screws):
        for _ in range(round(turn_s / dt)):
            out.append(TelemetrySample(round(t, 6), torque, True, s if with_index else None))
            t += dt
        for _ in range(round(gap_s / dt)):
            out.append(TelemetrySample(round(t, 6), 0.0, False, s if with_index else None))
            t += dt
    return out


def run(samples, limits=LIMITS):
    m = ScrewMonitor(limits)
    fired = [r for r in map(m.update, samples) if r]
    return m, fired


@pytest.mark.parametrize("with_index", [True, False])
def test_rotation_time_and_torque_per_screw(with_index):
    m, fired = run(
        fasten(with_index=with_index, torque=1.5),
        ScrewLimits(max_rotation_s=2.0, max_torque_nm=3.0, screw_gap_s=0.5),
    )
    s = m.summary()
    assert fired == [] and s["timeout"] is None
    assert [x["screw"] for x in s["screws"]] == [0, 1, 2]
    assert [x["rotation_s"] for x in s["screws"]] == pytest.approx([1.0, 1.0, 1.0])
    assert s["peak_torque_nm"] == pytest.approx(1.5) and s["total_rotation_s"] == pytest.approx(3.0)
    check_telemetry(s)  # a valid record field


def test_long_rotation_times_out_once():
    m, fired = run(fasten(screws=2, turn_s=2.5))
    assert len(fired) == 1 and fired[0].startswith("screw 0 rotation 2.10 s > limit 2 s")
    assert m.timeout == fired[0]


def test_torque_spike_times_out_and_equal_to_limit_does_not():
    _, fired = run([TelemetrySample(0.0, 3.0, True, 0), TelemetrySample(0.1, -3.0, True, 0)])
    assert fired == []
    _, fired = run([TelemetrySample(0.0, 1.0, True, 0), TelemetrySample(0.1, -3.4, True, 1)])
    assert fired == ["torque 3.40 N·m > limit 3 N·m (screw 1, t=0.10 s)"]


def test_trial_time_limit_and_out_of_order_samples():
    lim = ScrewLimits(max_rotation_s=9, max_torque_nm=9, max_trial_s=1.0)
    m, fired = run([TelemetrySample(t, 0.0, False) for t in (0.0, 0.5, 0.4, 1.2)], lim)
    assert m.out_of_order == 1 and fired and fired[0].startswith("trial time 1.2 s")


def test_short_pause_stays_on_the_same_screw():
    lim = ScrewLimits(max_rotation_s=9, max_torque_nm=9, screw_gap_s=0.5)
    m, _ = run(fasten(screws=2, turn_s=0.5, gap_s=0.2, with_index=False), lim)
    assert m.summary()["screws_seen"] == 1


def test_limits_from_the_config_file():
    lim = load_limits(REPO / "configs/real_robot/limits.yaml", "screw_fastening")
    assert lim.n_screws == 3 and lim.max_rotation_s > 0 and lim.max_torque_nm > 0
    with pytest.raises(LimitsError, match="no limits for task 'peg'; it has: screw_fastening"):
        load_limits(REPO / "configs/real_robot/limits.yaml", "peg")
    with pytest.raises(LimitsError, match="max_torque_nm=-1 must be a positive number"):
        ScrewLimits.from_mapping({"max_rotation_s": 1, "max_torque_nm": -1})
    with pytest.raises(LimitsError, match="unknown limit"):
        ScrewLimits.from_mapping({"max_rotation_s": 1, "max_torque_nm": 1, "max_rpm": 2})


def test_feed_registry_lists_known_kinds():
    assert open_feed("none") is None
    with pytest.raises(TelemetryFormatError, match="KIND one of: replay, file, lerobot"):
        open_feed("serial:/dev/ttyUSB0")


def write_jsonl(path, samples, end=False):
    with path.open("w") as f:
        for s in samples:
            f.write(
                json.dumps({"t": s.t, "torque_nm": s.torque_nm, "rotating": s.rotating, "screw": s.screw})
                + "\n"
            )
        if end:
            f.write('{"end": true}\n')
    return path


def test_replay_source_reads_a_file(tmp_path):
    path = write_jsonl(tmp_path / "trial.jsonl", fasten(screws=1))
    got = list(FileSource(path).samples())
    assert got == fasten(screws=1)
    feed = open_feed(f"replay:{tmp_path}/trial_{{trial}}.jsonl")
    assert feed.for_trial("ars_ref", 0) is None  # no file for this trial: no telemetry
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0, "torque_nm": 1}\n')
    with pytest.raises(TelemetryFormatError, match="bad.jsonl:1: not a telemetry sample"):
        list(FileSource(bad).samples())


def test_followed_file_yields_lines_as_they_are_written(tmp_path):
    path = tmp_path / "live.jsonl"
    src = FileSource(path, follow=True, poll_s=0.01)
    got = []
    reader = threading.Thread(target=lambda: got.extend(src.samples()))
    reader.start()
    samples = fasten(screws=1, turn_s=0.3, gap_s=0.0)
    with path.open("w") as f:
        for s in samples:
            line = json.dumps({"t": s.t, "torque_nm": s.torque_nm, "rotating": s.rotating})
            f.write(line[:5])  # a half-written line must wait for its end
            f.flush()
            f.write(line[5:] + "\n")
            f.flush()
        f.write('{"end": true}\n')
    reader.join(timeout=300)  # a bound for failures only
    assert not reader.is_alive()
    assert [s.t for s in got] == [s.t for s in samples]


class FakeRobot:
    """Stands in for a connected LeRobot robot: ``get_observation()`` returns a dict."""

    def __init__(self, n=6):
        self.i, self.n = 0, n

    def get_observation(self):
        self.i += 1
        return {
            "screwdriver.torque": np.float32(0.5 if self.i < self.n else 4.0),
            "screwdriver.vel": 2.0,
            "shoulder.pos": 0.1,
            "wrist": np.zeros((8, 8, 3), np.uint8),
        }


def test_lerobot_feed_maps_observations_and_records_a_trial(tmp_path):
    feed = LeRobotFeed(
        torque_key="screwdriver.torque",
        rotating_key="screwdriver.vel",
        robot=FakeRobot(),
        rotating_above=0.1,
        hz=200.0,
    )
    sample = feed.to_sample(FakeRobot().get_observation(), 0.0)
    assert sample.rotating and sample.torque_nm == pytest.approx(0.5) and set(sample.images) == {"wrist"}
    with pytest.raises(TelemetryFormatError, match="no key 'nope'; it has: screwdriver.torque"):
        LeRobotFeed(torque_key="nope", rotating_key="screwdriver.vel", robot=FakeRobot()).to_sample(
            FakeRobot().get_observation(), 0.0
        )

    rrd = tmp_path / "rec" / "trial_0000.rrd"
    mon = TrialMonitor(feed.for_trial("ars_ref", 0), LIMITS, rrd, "ars_ref", 0).start()
    assert mon.timed_out.wait(timeout=300)  # a bound for failures only
    summary, path = mon.stop(final_event="outcome: timeout")
    feed.close()
    assert summary["timeout"].startswith("torque 4.00 N·m > limit 3 N·m")
    assert path == str(rrd) and rrd.stat().st_size > 0
    assert not list(rrd.parent.glob(".*.tmp"))
    from rerun.chunk import RrdReader

    schema = str(RrdReader(str(rrd)).store().schema())
    for entity in ("/telemetry/torque_nm", "/telemetry/rotating", "/camera/wrist", "/events"):
        assert entity in schema
    assert "trial_time" in schema


def test_lerobot_is_not_imported_by_the_package():
    import subprocess

    code = (
        "import real_robot.__main__, real_robot.store, real_robot.session_loop, real_robot.report, sys; "
        "print(any(m.split('.')[0] in ('torch', 'lerobot') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
