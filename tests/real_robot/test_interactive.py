"""The operator CLI driven through a pseudo-terminal: verdicts, corrections, SIGKILL and resume, blind
interleaved plans, telemetry timeouts with per-trial recordings."""

from __future__ import annotations

import json
import sqlite3
import sys

import pytest
from pty_driver import PtyProcess
from rr_helpers import REPO, cli_env, make_spec

from real_robot.schedule import interleaved
from real_robot.store import TrialStore

START = r"Enter = start, c = correct the previous trial, q = quit: "
RESULT = r"result \(s / f \[reason\] / a \[reason\] / t, x = not run\): "


def operator(*args: str) -> PtyProcess:
    return PtyProcess([sys.executable, "-m", "real_robot", "session", *args], cwd=str(REPO), env=cli_env())


@pytest.fixture
def screens():
    opened: list[PtyProcess] = []
    yield opened
    for p in opened:
        p.close()


def trial(p: PtyProcess, verdict: str, expect: str) -> None:
    p.expect(START)
    p.send("")
    p.expect(RESULT)
    p.send(verdict)
    p.expect(expect)


def test_prompt_logs_verdicts_corrects_and_resumes(sqlite_db, screens):
    db = sqlite_db
    args = [
        f"db={db}",
        "config=ars_ref",
        "checkpoint=ckpt/ars_ref/200000",
        "step=200000",
        "trials=4",
        "operator=alice",
    ]
    p = operator("start", *args)
    screens.append(p)
    p.expect("created session ars_ref")
    p.expect(r"trial 1 of 4: ars_ref, trial index 0")
    p.expect(START)
    p.send("")
    p.expect(RESULT)
    p.send("maybe")  # unknown verdicts are explained, not logged
    p.expect("s = success, f \\[reason\\] = failure")
    p.expect(RESULT)
    p.send("s")
    p.expect("logged ars_ref trial 0: success")
    trial(p, "f missed screw 2", r"logged ars_ref trial 1: failure \(missed screw 2\)")
    p.expect(START)
    p.send("c")
    p.expect(r"new verdict for the previous trial \(was failure\)")
    p.send("a feeder jammed")
    p.expect(r"corrected ars_ref trial 1: aborted \(feeder jammed\)")
    p.expect(START)
    p.send("q")
    p.expect("resume with: python -m real_robot session resume config=ars_ref")
    assert p.wait() == 0

    with TrialStore.open(db) as st:
        cur = {t.record.trial: t.record for t in st.current_trials()}
        assert {i: r.outcome for i, r in cur.items()} == {0: "success", 1: "aborted"}
        assert cur[1].reason == "feeder jammed" and cur[0].operator == "alice"
        assert cur[0].start_time <= cur[0].end_time and cur[0].duration_s >= 0
        assert len(st.history("ars_ref", 1)) == 2  # the correction did not overwrite

    again = operator("start", *args)  # the same start command resumes
    screens.append(again)
    again.expect("exists with these values: resuming")
    again.expect(r"ars_ref: 2 of 4 trials logged \(resuming\)")
    again.expect(r"trial 3 of 4: ars_ref, trial index 2")
    trial(again, "s", "logged ars_ref trial 2: success")
    trial(again, "t", "logged ars_ref trial 3: timeout")
    again.expect("all 4 planned trials are logged")
    assert again.wait() == 0


def test_sigkill_mid_trial_then_resume_continues_at_the_next_trial(sqlite_db, screens):
    db = sqlite_db
    p = operator("start", f"db={db}", "config=ars_ref", "checkpoint=ckpt", "trials=10", "operator=alice")
    screens.append(p)
    for i in range(3):
        trial(p, "s" if i != 1 else "f stripped", f"logged ars_ref trial {i}")
    p.expect(START)
    p.send("")  # trial 3 is running...
    p.expect(RESULT)
    p.kill9()  # ...when the process dies

    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert con.execute("SELECT trial_index, outcome FROM rr_trials ORDER BY trial_index").fetchall() == [
        (0, "success"),
        (1, "failure"),
        (2, "success"),
    ]
    con.close()

    r = operator("resume", f"db={db}", "config=ars_ref", "operator=alice")
    screens.append(r)
    r.expect(r"3 of 10 trials logged \(resuming\)")
    r.expect(r"trial 4 of 10: ars_ref, trial index 3")  # the trial in flight is run again
    trial(r, "s", "logged ars_ref trial 3: success")
    p2 = r
    p2.expect(START)
    p2.send("q")
    assert p2.wait() == 0
    with TrialStore.open(db) as st:
        assert sorted(i for _, i in st.logged()) == [0, 1, 2, 3]
        assert st.next_trial("ars_ref") == 4


def test_blind_interleaved_plan_hides_the_configuration(sqlite_db, tmp_path, screens):
    db = sqlite_db
    with TrialStore.open(db) as st:
        for c in ("alpha_cfg", "beta_cfg"):
            st.create_session(make_spec(c, trials=3))
    handoff = tmp_path / "next_policy.json"
    p = operator(
        "plan",
        f"db={db}",
        "name=day1",
        "configs=alpha_cfg,beta_cfg",
        "seed=5",
        "blind=true",
        f"handoff={handoff}",
        "operator=carol",
    )
    screens.append(p)
    p.expect("created plan day1: 2 configurations interleaved, blind")
    seen_handoff = []
    for k in range(6):
        p.expect(rf"trial {k + 1} of 6 \(blind\)")
        p.expect(START)
        seen_handoff.append(json.loads(handoff.read_text()))
        p.send("")
        p.expect(RESULT)
        p.send("s" if k % 2 else "f")
        p.expect("logged: " + ("success" if k % 2 else "failure"))
        if k == 2:  # stop half way and resume the plan
            p.expect(START)
            p.send("q")
            p.expect("session resume plan=day1")
            assert p.wait() == 0
            p = operator("resume", f"db={db}", "plan=day1", f"handoff={handoff}", "operator=carol")
            screens.append(p)
            p.expect(r"day1: 3 of 6 trials logged \(resuming\)")
    p.expect("all 6 planned trials are logged")
    assert p.wait() == 0
    screen = "".join(s.text for s in screens)
    assert "alpha_cfg" not in screen and "beta_cfg" not in screen and "ckpt/" not in screen

    expected = interleaved(["alpha_cfg", "beta_cfg"], {"alpha_cfg": 3, "beta_cfg": 3}, seed=5)
    assert [(h["config"], h["trial"]) for h in seen_handoff] == expected
    assert seen_handoff[0]["checkpoint"] == f"ckpt/{expected[0][0]}/200000"
    assert json.loads(handoff.read_text())["state"] == "logged"
    with TrialStore.open(db) as st:
        by_slot = {(t.record.config, t.record.trial): t.record.outcome for t in st.current_trials()}
    assert [by_slot[s] for s in expected] == ["failure", "success"] * 3


def _jsonl(path, torques):
    path.write_text(
        "".join(
            json.dumps({"t": 0.1 * i, "torque_nm": q, "rotating": True, "screw": 0}) + "\n"
            for i, q in enumerate(torques)
        )
    )


def test_telemetry_timeout_is_logged_without_a_verdict(sqlite_db, tmp_path, screens):
    db = sqlite_db
    tel = tmp_path / "telemetry"
    tel.mkdir()
    _jsonl(tel / "trial_0.jsonl", [0.5, 1.0, 9.5, 0.4])  # a torque spike past the 3 N·m limit
    _jsonl(tel / "trial_1.jsonl", [0.5, 1.0, 1.2])  # within limits: the operator still has to judge it
    p = operator(
        "start",
        f"db={db}",
        "config=ars_ref",
        "checkpoint=ckpt",
        "trials=2",
        "operator=dan",
        f"telemetry=replay:{tel}/trial_{{trial}}.jsonl",
    )
    screens.append(p)
    p.expect(START)
    p.send("")
    p.expect(r"TIMEOUT \(telemetry\): torque 9.50 N·m > limit 3 N·m")
    p.expect(r"logged ars_ref trial 0: timeout \(torque 9.50")
    p.expect(START)
    p.send("")
    p.expect(RESULT)  # no timeout: the prompt waits for the human verdict
    p.send("s")
    p.expect("logged ars_ref trial 1: success")
    p.expect("all 2 planned trials are logged")
    assert p.wait() == 0

    with TrialStore.open(db) as st:
        cur = {t.record.trial: t.record for t in st.current_trials()}
    t0, t1 = cur[0], cur[1]
    assert (t0.outcome, t0.decided_by) == ("timeout", "telemetry")
    assert t0.telemetry["peak_torque_nm"] == 9.5 and t0.telemetry["timeout"].startswith("torque 9.50")
    assert (t1.outcome, t1.decided_by, t1.telemetry["timeout"]) == ("success", "operator", None)
    assert t1.telemetry["screws"][0]["rotation_s"] == pytest.approx(0.2)
    for r in (t0, t1):
        assert r.recording and r.recording.endswith(f"recordings/ars_ref/trial_{r.trial:04d}.rrd")
        from rerun.chunk import RrdReader

        assert "/telemetry/torque_nm" in str(RrdReader(r.recording).store().schema())
