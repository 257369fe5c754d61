"""The non-interactive commands as scripts use them: log (contract), status, summary (contract), export."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from rr_helpers import make_spec, run_cli

from real_robot.__main__ import main
from real_robot.records import TrialRecord
from real_robot.store import TrialStore


def cell_at(db):
    with TrialStore.open(db) as st:
        st.create_session(make_spec("ars_ref", trials=200, label="ARS + visual reference"))
        st.create_session(make_spec("ars_outcome", trials=200))
    return db


@pytest.fixture
def cell(db):
    """A store with two sessions, on SQLite and on PostgreSQL."""
    return cell_at(db)


def test_log_contract(cell):
    base = [f"db={cell}", "config=ars_ref", "trial=0"]
    ok = run_cli("log", *base, "outcome=success", "note=clean run", "operator=alice")
    assert ok.returncode == 0 and "logged: ars_ref trial 0 = success (revision 0)" in ok.stdout
    retry = run_cli("log", *base, "outcome=success", "note=clean run", "operator=alice")
    assert retry.returncode == 0 and "unchanged" in retry.stdout
    clash = run_cli("log", *base, "outcome=failure", "operator=alice")
    assert clash.returncode == 2
    assert clash.stderr.startswith("error: trial: trial 0 of 'ars_ref' already has outcome=success")
    assert "supersede=true" in clash.stderr and "Traceback" not in clash.stderr
    fix = run_cli("log", *base, "outcome=failure", "reason=screw 3 loose", "operator=alice", "supersede=true")
    assert fix.returncode == 0 and "superseding revision 0" in fix.stdout
    with TrialStore.open(cell) as st:
        assert [(h.revision, h.record.outcome) for h in st.history("ars_ref", 0)] == [
            (0, "success"),
            (1, "failure"),
        ]


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["trial=0", "outcome=partial"],
            "outcome='partial' is unknown; choose one of: success, failure, timeout",
        ),
        (["trial=200", "outcome=success"], "trial: 200 is beyond the planned count"),
        (["trial=-1", "outcome=success"], "trial: -1 is negative"),
        (
            ["trial=1", "outcome=failure", "start=2025-03-01T10:00:05Z", "end=2025-03-01T10:00:00Z"],
            "end_time: 2025-03-01T10:00:00.000000Z is 5.000 s before start_time",
        ),
        (
            ["trial=1", "outcome=success", 'telemetry={"screws": [{"rotation_s": -1}]}'],
            "telemetry.screws[0].rotation_s: negative duration",
        ),
        (["trial=x", "outcome=success"], "trial='x' is not a valid int"),
        (["outcome=success"], "missing required key trial="),
    ],
)
def test_log_refuses_invalid_records(cell, args, message, capsys):
    with pytest.raises(SystemExit) as e:
        raise SystemExit(main(["log", f"db={cell}", "config=ars_ref", *args]))
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    with TrialStore.open(cell) as st:
        assert st.count_records() == 0


def test_log_creates_the_store_and_session_it_needs(cell, tmp_path, capsys):
    """The scripting contract works on a fresh file: store and session are created, and said so."""
    assert main(["log", f"db={cell}", "config=ghost", "trial=0", "outcome=success"]) == 0
    assert "created a session for 'ghost'" in capsys.readouterr().err
    fresh = tmp_path / "fresh.db"
    assert main(["log", f"db={fresh}", "config=a", "trial=0", "outcome=success", "trials=5"]) == 0
    assert main(["log", f"db={fresh}", "config=a", "trial=5", "outcome=success"]) == 2
    assert "beyond the planned count of 'a' (5 trials" in capsys.readouterr().err
    with TrialStore.open(fresh) as st:
        assert st.session("a").spec.planned_trials == 5 and st.count_records() == 1
    assert main(["frobnicate"]) == 2
    assert "known: session, log, status, summary, export" in capsys.readouterr().err


def _fill(db):
    with TrialStore.open(db) as st:
        for i in range(200):
            o = "success" if i < 163 else ("timeout" if i < 170 else "failure")
            st.log_trial(
                TrialRecord("ars_ref", i, o, "bob", decided_by="telemetry" if o == "timeout" else "operator")
            )
        for i in range(204):
            o = "success" if i < 168 else ("failure" if i < 200 else "aborted")
            if i < 200:
                st.log_trial(TrialRecord("ars_outcome", i, o, "bob"))


def test_summary_contract(cell, tmp_path):
    _fill(cell)
    out = tmp_path / "report"
    r = run_cli("summary", f"db={cell}", f"out={out}")
    assert r.returncode == 0, r.stderr
    assert "Configuration" in r.stdout and "Success (%)" in r.stdout
    assert "ARS + visual reference" in r.stdout and "81.5" in r.stdout and "84.0 *" in r.stdout
    assert "p = 0.597" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    a, b = s["ars_ref"], s["ars_outcome"]
    assert (a["n"], a["successes"], a["rate"], a["timeouts"]) == (200, 163, 0.815, 7)
    assert a["ci_low"] == pytest.approx(0.7554, abs=1e-4) and a["ci_high"] == pytest.approx(0.8627, abs=1e-4)
    assert (b["n"], b["successes"], b["rate"]) == (200, 168, 0.84)
    assert round(a["pairwise"]["ars_outcome"], 3) == 0.597
    csv = pd.read_csv(out / "summary.csv")
    assert list(csv.config) == ["ars_ref", "ars_outcome"] and list(csv.n) == [200, 200]
    assert pd.read_parquet(out / "summary.parquet").rate.tolist() == [0.815, 0.84]
    assert (out / "summary.png").read_bytes()[:4] == b"\x89PNG"
    assert r"\textbf{84.0}" in (out / "summary.tex").read_text()


def test_summary_default_out_is_the_db_folder_and_status_shows_progress(sqlite_db, capsys):
    cell = cell_at(sqlite_db)
    with TrialStore.open(cell) as st:
        for i in range(3):
            st.log_trial(TrialRecord("ars_ref", i, "success", "bob"))
    assert main(["status", f"db={cell}"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("ars_ref "))
    assert " 3 " in row and " 200 " in row and "1.5%" in row
    assert "success" not in out  # status never shows results (safe beside a blind run)
    assert main(["summary", f"db={cell}", "plot=false", "configs=ars_ref"]) == 0
    s = json.loads((cell.parent / "summary.json").read_text())
    assert [k for k in s if not k.startswith("_")] == ["ars_ref"] and s["ars_ref"]["n"] == 3


def test_export_csv_and_parquet_with_history(cell, tmp_path, capsys):
    tel = {"screws": [{"screw": 0, "rotation_s": 1.2, "peak_torque_nm": 1.9}], "timeout": None}
    with TrialStore.open(cell) as st:
        st.log_trial(TrialRecord("ars_ref", 0, "success", "bob", telemetry=tel))
        st.log_trial(TrialRecord("ars_ref", 0, "failure", "bob", reason="loose"), supersede=True)
        st.log_trial(TrialRecord("ars_ref", 1, "success", "bob", telemetry=tel))
    assert main(["export", f"db={cell}", f"out={tmp_path / 't.csv'}"]) == 0
    cur = pd.read_csv(tmp_path / "t.csv")
    assert list(zip(cur.trial, cur.outcome, strict=True)) == [(0, "failure"), (1, "success")]
    assert cur.screw0_rotation_s.tolist()[1] == 1.2
    assert main(["export", f"db={cell}", f"out={tmp_path / 'h.parquet'}", "history=true"]) == 0
    hist = pd.read_parquet(tmp_path / "h.parquet")
    assert hist[["trial", "revision", "current"]].values.tolist() == [
        [0, 0, False],
        [0, 1, True],
        [1, 0, True],
    ]
    assert main(["export", f"db={cell}", "out=t.xlsx"]) == 2
    assert "end the name in .csv or .parquet" in capsys.readouterr().err


def test_session_plan_names_each_missing_session_and_the_command_that_creates_it(sqlite_db):
    """A plan over configurations without sessions writes nothing and prints the start command for each."""
    plan = ["session", "plan", f"db={sqlite_db}", "name=day1", "configs=bc_demo,ars_ref", "seed=7"]
    none = run_cli(*plan)
    assert none.returncode == 2 and not sqlite_db.exists()
    assert "no session for 'bc_demo', 'ars_ref'" in none.stderr and "known: none yet" in none.stderr
    start = f"python -m real_robot session start db={sqlite_db} config="
    assert f"{start}bc_demo checkpoint=PATH step=N seed=S trials=200 run=false" in none.stderr
    assert f"{start}ars_ref checkpoint=PATH step=N seed=S trials=200 run=false" in none.stderr

    made = run_cli(
        "session", "start", f"db={sqlite_db}", "config=ars_ref", "checkpoint=ck", "trials=50", "run=false"
    )
    assert made.returncode == 0, made.stderr
    assert "created session ars_ref (50 trials)" in made.stdout
    assert f"python -m real_robot session resume db={sqlite_db} config=ars_ref" in made.stdout
    assert "configs=BASELINE,ars_ref" in made.stdout  # the only session: says to create the baseline's

    one = run_cli(*plan)
    assert one.returncode == 2 and "Traceback" not in one.stderr
    assert "no session for 'bc_demo' in" in one.stderr and "(known: ars_ref)" in one.stderr
    assert f"{start}bc_demo checkpoint=PATH step=N seed=S trials=50 run=false" in one.stderr  # as ars_ref
    assert "config=ars_ref checkpoint=PATH" not in one.stderr
    with TrialStore.open(sqlite_db) as st:
        assert st.plans() == []

    base = run_cli(
        "session", "start", f"db={sqlite_db}", "config=bc_demo", "checkpoint=b", "trials=50", "run=false"
    )
    assert base.returncode == 0, base.stderr
    assert (
        f"session plan db={sqlite_db} name=day1 configs=ars_ref,bc_demo seed=7 blind=true run=true"
        in base.stdout
    )
    planned = run_cli(*plan, "run=false")
    assert planned.returncode == 0, planned.stderr
    assert "created plan day1: 2 configurations interleaved" in planned.stdout
    assert f"next, the operator's prompt: python -m real_robot session resume db={sqlite_db} plan=day1" in (
        planned.stdout
    )


def test_suggested_commands_hide_the_password_and_leave_out_a_db_from_the_environment():
    from real_robot.commands.session import _db

    assert _db({"db": "postgresql+psycopg://rr:s3cret@host:5432/trials"}) == (
        "db='postgresql+psycopg://rr:***@host:5432/trials' "  # quoted: * is a shell pattern
    )
    assert _db({"db": ""}) == ""
    assert _db({"db": "my cell.db"}) == "db='my cell.db' "
