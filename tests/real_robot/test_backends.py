"""The same trials on SQLite and on PostgreSQL give the same status, summary and export (apart from each
record's time and writer), and a PostgreSQL URL's password never shows: not in errors, logs, exports or
reports."""

from __future__ import annotations

import json
import socket

import pandas as pd
import pytest
from rr_helpers import make_spec, run_cli

from real_robot.records import TrialRecord
from real_robot.store import StoreError, TrialStore

VARIES = ("logged_at", "logged_from", "record_id", "supersedes")  # time, writer and random ids


def _fill(db) -> None:
    tel = {"screws": [{"screw": 0, "rotation_s": 1.5, "peak_torque_nm": 2.0}], "timeout": None}
    with TrialStore.open(db) as st:
        st.create_session(make_spec("ars_ref", trials=40, label="ARS + visual reference"))
        st.create_session(make_spec("vanilla", trials=40))
        for i in range(40):
            st.log_trial(TrialRecord("ars_ref", i, "success" if i % 4 else "failure", "ann", telemetry=tel))
            if i < 35:
                st.log_trial(TrialRecord("vanilla", i, "success" if i % 2 else "timeout", "bob"))
        st.log_trial(TrialRecord("ars_ref", 3, "success", "ann", note="re-read the video"), supersede=True)


def _outputs(db, out):
    status = run_cli("status", f"db={db}")
    summary = run_cli("summary", f"db={db}", f"out={out}", "plot=false")
    export = run_cli("export", f"db={db}", f"out={out / 'trials.csv'}", "history=true")
    for r in (status, summary, export):
        assert r.returncode == 0, r.stderr
    return status, summary, export


def _comparable_summary(out):
    s = json.loads((out / "summary.json").read_text())
    return {k: v for k, v in s.items() if not k.startswith("_")}


@pytest.mark.postgres
def test_both_backends_give_identical_results(pg, tmp_path):
    sqlite, postgres = tmp_path / "cell.db", pg.new_database()
    outs = {}
    for name, db in (("sqlite", sqlite), ("postgresql", postgres)):
        _fill(db)
        outs[name] = (_outputs(db, tmp_path / name), tmp_path / name)
    (st_a, su_a, _), out_a = outs["sqlite"]
    (st_b, su_b, _), out_b = outs["postgresql"]
    table = [r.stdout.split("\n", 1)[1] for r in (st_a, st_b)]  # below the line naming the store
    assert table[0] == table[1] and "(postgresql, schema v2)" in st_b.stdout
    assert _comparable_summary(out_a) == _comparable_summary(out_b)
    a, b = (pd.read_csv(o / "trials.csv") for o in (out_a, out_b))
    assert a.supersedes.notna().tolist() == b.supersedes.notna().tolist()  # the same revision chains
    a, b = (t.drop(columns=list(VARIES)) for t in (a, b))
    assert len(a) == 76 and a.equals(b)  # 75 trials, one of them with two revisions


@pytest.mark.postgres
def test_the_password_never_shows(pg, tmp_path):
    url = pg.new_database()
    _fill(url)
    outputs = _outputs(url, tmp_path / "out")
    seen = "".join(r.stdout + r.stderr for r in outputs)
    seen += "".join(p.read_text(errors="ignore") for p in (tmp_path / "out").iterdir())
    assert pg.password not in seen
    assert "ars:***@127.0.0.1" in "".join(r.stdout for r in outputs)


@pytest.mark.postgres
def test_bad_servers_are_named_without_the_password(pg):
    name = pg.new_database().rsplit("/", 1)[1]
    wrong = pg.url(name, password="not-the-password")
    with pytest.raises(StoreError, match=r"password authentication failed") as e:
        TrialStore.open(wrong)
    assert "not-the-password" not in str(e.value) and f"ars:***@127.0.0.1:{pg.port}/{name}" in str(e.value)

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        closed = s.getsockname()[1]
    gone = f"postgresql+psycopg://ars:s3cret@127.0.0.1:{closed}/cells"
    r = run_cli("status", f"db={gone}")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert (
        f"db=postgresql+psycopg://ars:***@127.0.0.1:{closed}/cells: cannot open the trial store" in r.stderr
    )
    assert "s3cret" not in r.stderr + r.stdout
