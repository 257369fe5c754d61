"""The review store: append-only decisions in SQLite, the newest in force, one dataset per store."""

from __future__ import annotations

import sqlite3
import subprocess
import sys

import pytest

from ars.curation.review_store import NewDecision, ReviewStore, ReviewStoreError, dataset_identity

ID = dataset_identity("lerobot", ["d", "r"])


def test_newest_decision_supersedes_and_history_is_kept(tmp_path):
    s = ReviewStore(tmp_path / "review.db", ID)
    assert s.revision() == 0 and s.current() == {}
    a = s.add(NewDecision("r", 0, "fp0", "accept", "ann"))
    b = s.add(NewDecision("r", 0, "fp0", "exclude", "bob", reason="camera blocked"))
    c = s.add(
        NewDecision(
            "r", 1, "fp1", "correct", "ann", segments=[dict(start=0, end=3, start_value=0, end_value=9)]
        )
    )
    assert (a.id, b.id, c.id) == (1, 2, 3) and s.revision() == 3
    now = s.current()
    assert now[("r", 0)].kind == "exclude" and now[("r", 0)].reason == "camera blocked"
    assert now[("r", 1)].segments == [dict(start=0, end=3, start_value=0, end_value=9)]
    assert [d.kind for d in s.history("r", 0)] == ["accept", "exclude"]
    assert s.history("r", 0)[0].created_at.endswith("+00:00")
    again = ReviewStore(tmp_path / "review.db", ID)  # reopening reads the same decisions
    assert again.current() == now


def test_nothing_is_updated_or_deleted(tmp_path):
    s = ReviewStore(tmp_path / "review.db", ID)
    s.add(NewDecision("r", 0, "fp0", "accept", "ann"))
    con = sqlite3.connect(tmp_path / "review.db")
    for sql in ("UPDATE decisions SET kind = 'exclude'", "DELETE FROM decisions"):
        with pytest.raises(sqlite3.IntegrityError, match="append-only"):
            con.execute(sql)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_bad_decisions_are_refused(tmp_path):
    s = ReviewStore(tmp_path / "review.db", ID)
    with pytest.raises(ValueError, match="kind='undo'"):
        s.add(NewDecision("r", 0, "fp", "undo", "ann"))
    with pytest.raises(ValueError, match="reviewer"):
        s.add(NewDecision("r", 0, "fp", "accept", "  "))
    with pytest.raises(ValueError, match="segments"):
        s.add(NewDecision("r", 0, "fp", "correct", "ann"))
    assert s.revision() == 0


def test_a_store_of_another_dataset_or_not_a_store_is_refused_by_name(tmp_path):
    ReviewStore(tmp_path / "review.db", ID)
    with pytest.raises(
        ReviewStoreError,
        match=r"holds reviews of dataset 'lerobot \[d, r\]', not of this run's 'other \[x\]'",
    ):
        ReviewStore(tmp_path / "review.db", dataset_identity("other", ["x"]))
    other = tmp_path / "trials.db"
    sqlite3.connect(other).execute("CREATE TABLE trials (id INTEGER)")
    with pytest.raises(ReviewStoreError, match="not a review store"):
        ReviewStore(other, ID)
    (tmp_path / "junk.db").write_text("not sqlite at all " * 100)
    with pytest.raises(ReviewStoreError, match="not a review store"):
        ReviewStore(tmp_path / "junk.db", ID)


WRITER = """
import sys
from ars.curation.review_store import NewDecision, ReviewStore
s = ReviewStore(sys.argv[1], sys.argv[2])
for i in range(int(sys.argv[4])):
    s.add(NewDecision("r", i % 3, "fp", "accept", sys.argv[3], reason=str(i)))
"""


def test_two_reviewers_at_once_are_both_recorded_in_order(tmp_path):
    db = tmp_path / "review.db"
    ReviewStore(db, ID)
    procs = [
        subprocess.Popen([sys.executable, "-c", WRITER, str(db), ID, name, "40"]) for name in ("ann", "bob")
    ]
    assert [p.wait(timeout=120) for p in procs] == [0, 0]
    s = ReviewStore(db, ID)
    rows = [d for e in range(3) for d in s.history("r", e)]
    assert s.revision() == 80 and len(rows) == 80
    for name in ("ann", "bob"):  # each writer's decisions are all there, in the order it made them
        assert sorted((d.id, int(d.reason)) for d in rows if d.reviewer == name) == sorted(
            zip(sorted(d.id for d in rows if d.reviewer == name), range(40), strict=True)
        )
