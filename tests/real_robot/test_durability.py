"""Two writer processes on one store, and a writer killed with SIGKILL mid-session, on SQLite and on
PostgreSQL (the database's own constraints and transactions keep it right, no locks of ours)."""

from __future__ import annotations

import json
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

from rr_helpers import HERE, REPO, cli_env, make_spec
from writer_proc import OWN, SHARED_RACE, SHARED_SAME

from real_robot.store import TrialStore


def _sql(db, query: str) -> list[tuple]:
    with TrialStore.open(db, create=False) as st, st.engine.connect() as conn:
        return [tuple(r) for r in conn.exec_driver_sql(query).all()]


def _intact(db) -> None:
    """SQLite's own integrity check (PostgreSQL's guarantees are its WAL's; its tables are read below)."""
    if isinstance(db, Path):
        con = sqlite3.connect(db)
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        con.close()


def _writer(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(HERE / "writer_proc.py"), *args],
        cwd=REPO,
        env=cli_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_two_processes_writing_hundreds_of_trials(tmp_path, db):
    with TrialStore.open(db) as st:
        for name in ("own_a", "own_b"):
            st.create_session(make_spec(name, trials=OWN))
        st.create_session(make_spec("shared", trials=SHARED_SAME + SHARED_RACE))
    go = tmp_path / "go"
    procs = [_writer("concurrent", str(db), name, str(go)) for name in ("a", "b")]
    for p in procs:
        assert p.stdout.readline().strip() == "ready", p.stderr.read()
    go.touch()  # both start writing at once
    tallies = []
    for p in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
        tallies.append(json.loads(out.strip().splitlines()[-1]))
    a, b = tallies
    both = lambda k: a.get(k, 0) + b.get(k, 0)  # noqa: E731
    assert a["own_inserted"] == b["own_inserted"] == OWN
    assert both("same_inserted") == SHARED_SAME and both("same_unchanged") == SHARED_SAME
    assert both("race_inserted") == SHARED_RACE and both("race_conflict") == SHARED_RACE

    _intact(db)
    per_config = dict(
        _sql(
            db,
            "SELECT s.config, COUNT(*) FROM rr_trials t JOIN rr_sessions s USING (session_id) "
            "GROUP BY s.config",
        )
    )
    assert per_config == {"own_a": OWN, "own_b": OWN, "shared": SHARED_SAME + SHARED_RACE}
    dupes = _sql(
        db,
        "SELECT session_id, trial_index, COUNT(*) FROM rr_trials "
        "GROUP BY session_id, trial_index HAVING COUNT(*) > 1",
    )
    assert dupes == []
    assert _sql(db, "SELECT MAX(revision) FROM rr_trials") == [(0,)]
    with TrialStore.open(db) as st:
        notes = {t.record.note for t in st.current_trials("shared") if t.record.trial >= SHARED_SAME}
        assert notes <= {"from a", "from b"}  # each raced trial holds exactly one writer's record


def test_sigkill_mid_session_loses_nothing_committed_and_resumes(db):
    # More trials than the writer can commit while the test is not reading: once the pipe is full it blocks
    # on its next acknowledgement, so it is always alive, mid-session, when the kill comes.
    n = 100_000
    with TrialStore.open(db) as st:
        st.create_session(make_spec("ars_ref", trials=n))
    p = _writer("steady", str(db), "ars_ref", str(n))
    acknowledged = []
    while len(acknowledged) < 60:
        line = p.stdout.readline()
        assert line, p.stderr.read()
        acknowledged.append(int(line.split()[1]))
    p.send_signal(signal.SIGKILL)  # mid-write: the writer is committing as fast as it can
    p.wait(timeout=30)
    assert p.returncode == -signal.SIGKILL

    _intact(db)
    with TrialStore.open(db) as st:
        logged = sorted(i for _, i in st.logged(["ars_ref"]))
        assert set(acknowledged) <= set(logged)  # every acknowledged commit survived
        assert logged == list(range(len(logged)))  # and nothing half-written or out of order
        resume_at = st.next_trial("ars_ref")
        assert resume_at == len(logged)

    p2 = _writer("steady", str(db), "ars_ref", str(resume_at + 5))
    out, err = p2.communicate(timeout=60)
    assert p2.returncode == 0, err
    assert out.split()[1] == str(resume_at)  # the resumed run continues at the next index
    with TrialStore.open(db) as st:
        assert st.next_trial("ars_ref") == resume_at + 5
        assert st.count_records() == resume_at + 5
