"""Validation of sessions and trial records at the edge: every refusal names its field."""

from __future__ import annotations

import pytest

from real_robot import times
from real_robot.records import RecordError, SessionSpec, TrialRecord, check_in_session


def rec(**kw) -> TrialRecord:
    base = dict(config="ars_ref", trial=0, outcome="success", operator="alice")
    return TrialRecord(**{**base, **kw})


@pytest.mark.parametrize(
    "kw, field, words",
    [
        (dict(outcome="partial"), "outcome", "success, failure, timeout, aborted"),
        (dict(trial=-1), "trial", "start at 0"),
        (dict(trial="3"), "trial", "integer"),
        (dict(config="ars ref"), "config", "valid name"),
        (dict(operator=" "), "operator", "empty"),
        (
            dict(start_time="2025-03-01T10:00:05Z", end_time="2025-03-01T10:00:00Z"),
            "end_time",
            "negative duration",
        ),
        (dict(start_time="2025-03-01T10:00:00"), "start_time", "append Z"),
        (dict(end_time="yesterday"), "end_time", "ISO-8601"),
        (
            dict(telemetry={"screws": [{"screw": 0, "rotation_s": -0.5}]}),
            "telemetry.screws[0].rotation_s",
            "negative",
        ),
        (dict(telemetry={"peak_torque_nm": float("nan")}), "telemetry.peak_torque_nm", "finite"),
        (dict(telemetry={"x": object()}), "telemetry.x", "JSON-like"),
        (dict(reason="it went fine"), "reason", "note="),
        (dict(decided_by="telemetry"), "outcome", "human evaluator"),
        (dict(decided_by="robot", outcome="timeout"), "decided_by", "operator, telemetry"),
    ],
)
def test_invalid_records_name_the_field(kw, field, words):
    with pytest.raises(RecordError) as e:
        rec(**kw)
    assert e.value.field == field
    assert str(e.value).startswith(f"{field}: ")
    assert words in str(e.value)


def test_trial_beyond_planned_count_is_refused():
    check_in_session(rec(trial=199), 200)
    with pytest.raises(RecordError, match=r"^trial: 200 is beyond the planned count .*0\.\.199"):
        check_in_session(rec(trial=200), 200)


def test_times_are_normalised_to_utc_and_durations_computed():
    r = rec(start_time="2025-03-01T11:00:00+01:00", end_time=1740823212.5, outcome="failure", reason="  x ")
    assert r.start_time == "2025-03-01T10:00:00.000000Z"
    assert r.end_time == times.from_epoch(1740823212.5)
    assert r.duration_s == pytest.approx(12.5)
    assert r.reason == "x"


def test_content_hash_is_stable_and_sensitive():
    a = rec(telemetry={"screws": [{"screw": 0, "rotation_s": 1.0}], "peak_torque_nm": 1.2})
    b = rec(telemetry={"peak_torque_nm": 1.2, "screws": [{"rotation_s": 1.0, "screw": 0}]})
    assert a.content_hash() == b.content_hash()  # key order does not matter
    assert a.content_hash() != rec(note="retightened").content_hash()


def test_telemetry_may_time_a_trial_out():
    r = rec(outcome="timeout", decided_by="telemetry", reason="torque 3.4 N·m > limit 3 N·m")
    assert r.decided_by == "telemetry"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(planned_trials=0), "trials"),
        (dict(seed=1.5), "seed"),
        (dict(checkpoint_step=-3), "step"),
        (dict(checkpoint=""), "checkpoint"),
        (dict(task="screw task"), "task"),
    ],
)
def test_invalid_sessions_name_the_field(kw, field):
    base = dict(config="ars_ref", checkpoint="ckpt", seed=0)
    with pytest.raises(RecordError) as e:
        SessionSpec(**{**base, **kw})
    assert e.value.field == field


def test_session_defaults_follow_the_paper_protocol():
    s = SessionSpec(config="ars_ref", checkpoint="ckpt/200000", seed=0, checkpoint_step=200_000)
    assert s.planned_trials == 200 and s.task == "screw_fastening"
    assert s.identity() == {
        "checkpoint": "ckpt/200000",
        "step": 200_000,
        "seed": 0,
        "task": "screw_fastening",
        "trials": 200,
    }
