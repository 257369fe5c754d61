"""The trial store: write rules (idempotent retry, conflict, supersede), sessions, plans, schema."""

from __future__ import annotations

import sqlite3

import pytest
from rr_helpers import make_spec
from sqlalchemy import select

from real_robot import schema
from real_robot.records import RecordError, TrialRecord
from real_robot.store import StoreError, TrialConflict, TrialStore


def rec(trial=0, outcome="success", **kw) -> TrialRecord:
    return TrialRecord(
        config=kw.pop("config", "ars_ref"), trial=trial, outcome=outcome, operator="alice", **kw
    )


@pytest.fixture
def s(store):
    store.create_session(make_spec("ars_ref", trials=10))
    return store


def test_sqlite_store_is_wal_and_versioned(sqlite_db):
    db = sqlite_db
    s = TrialStore.open(db)
    s.create_session(make_spec("ars_ref", trials=10))
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert s.schema_version() == schema.SCHEMA_VERSION
    assert s.backend == "sqlite"
    con.close()
    with s.engine.connect() as conn:  # FULL: a commit is on disk before it returns (power cuts)
        assert conn.exec_driver_sql("PRAGMA synchronous").scalar() == 2
    s.close()


def test_readers_do_not_wait_for_a_writer(s, db):
    other = TrialStore.open(db, create=False)
    with s.engine.begin() as conn:  # holds the write lock, as a writer mid-transaction does
        conn.execute(schema.meta.select())
        assert [x.spec.config for x in other.sessions()] == ["ars_ref"]
        assert other.next_trial("ars_ref") == 0
    other.close()


def test_identical_retry_is_a_noop(s):
    r = rec(3, note="clean", start_time="2025-03-01T10:00:00Z", end_time="2025-03-01T10:01:00Z")
    first = s.log_trial(r)
    again = s.log_trial(
        rec(3, note="clean", start_time="2025-03-01T10:00:00Z", end_time="2025-03-01T10:01:00Z")
    )
    assert (first.status, again.status) == ("inserted", "unchanged")
    assert again.stored.record_id == first.stored.record_id
    assert s.count_records() == 1


def test_different_record_for_a_logged_trial_is_refused(s):
    s.log_trial(rec(3))
    with pytest.raises(
        TrialConflict, match=r"^trial: trial 3 of 'ars_ref' already has outcome=success.*supersede=true"
    ):
        s.log_trial(rec(3, "failure", reason="missed screw 3"))
    assert s.count_records() == 1


def test_supersede_appends_a_revision_and_keeps_the_history(s):
    first = s.log_trial(rec(3)).stored
    fix = s.log_trial(rec(3, "failure", reason="screw 3 loose on inspection"), supersede=True)
    assert fix.status == "superseded"
    assert (fix.stored.revision, fix.stored.supersedes) == (1, first.record_id)
    hist = s.history("ars_ref", 3)
    assert [(h.revision, h.record.outcome) for h in hist] == [(0, "success"), (1, "failure")]
    assert [t.record.outcome for t in s.current_trials()] == ["failure"]
    # retrying the correction, or the original write arriving late, changes nothing
    assert (
        s.log_trial(rec(3, "failure", reason="screw 3 loose on inspection"), supersede=True).status
        == "unchanged"
    )
    assert s.log_trial(rec(3)).status == "unchanged"
    assert s.count_records() == 2
    # reverting needs supersede again and makes a third revision
    assert s.log_trial(rec(3), supersede=True).stored.revision == 2
    assert [t.record.outcome for t in s.current_trials()] == ["success"]


def test_supersede_without_a_previous_record_just_inserts(s):
    assert s.log_trial(rec(4), supersede=True).status == "inserted"


def test_trial_beyond_planned_and_unknown_config_are_refused(s):
    with pytest.raises(RecordError, match=r"^trial: 10 is beyond the planned count"):
        s.log_trial(rec(10))
    with pytest.raises(StoreError, match=r"^config: no session for 'nope' \(known: ars_ref\)"):
        s.log_trial(rec(0, config="nope"))
    assert s.count_records() == 0


def test_next_trial_fills_the_lowest_gap(s):
    for i in (0, 1, 3):
        s.log_trial(rec(i))
    assert s.next_trial("ars_ref") == 2
    for i in range(10):
        s.log_trial(rec(i))
    assert s.next_trial("ars_ref") is None


def test_session_start_twice_resumes_and_differences_are_named(s):
    again, created = s.create_session(make_spec("ars_ref", trials=10))
    assert not created and again.spec.config == "ars_ref"
    with pytest.raises(
        StoreError, match=r"^seed: config 'ars_ref' already has a session with seed=0 \(not 1\)"
    ):
        s.create_session(make_spec("ars_ref", trials=10, seed=1))
    with pytest.raises(StoreError, match=r"^checkpoint: "):
        s.create_session(make_spec("ars_ref", trials=10, checkpoint="other"))


def test_plans_are_idempotent_and_checked(s):
    s.create_session(make_spec("bc_demo", trials=10))
    p, created = s.create_plan("day1", ["ars_ref", "bc_demo"], seed=3, blind=True)
    assert created and p.blind
    assert s.create_plan("day1", ["ars_ref", "bc_demo"], seed=3, blind=True)[1] is False
    with pytest.raises(StoreError, match=r"^name: plan 'day1' exists"):
        s.create_plan("day1", ["ars_ref", "bc_demo"], seed=4, blind=True)
    with pytest.raises(StoreError, match=r"^config: no session for 'ghost'"):
        s.create_plan("day2", ["ars_ref", "ghost"], seed=0, blind=False)


def test_reading_commands_do_not_create_a_store(tmp_path):
    with pytest.raises(StoreError, match="no trial store there"):
        TrialStore.open(tmp_path / "typo.db", create=False)
    assert not (tmp_path / "typo.db").exists()


def test_sqlalchemy_url_works_like_a_path(tmp_path):
    url = f"sqlite:///{tmp_path / 'via_url.db'}"
    with TrialStore.open(url) as st:
        st.create_session(make_spec("ars_ref", trials=2))
        st.log_trial(rec(1))
    with TrialStore.open(tmp_path / "via_url.db", create=False) as st:
        assert [t.record.trial for t in st.current_trials()] == [1]


def test_v1_store_is_migrated_keeping_its_trials(db):
    st = TrialStore.open(db)
    with st.engine.begin() as conn:  # rebuild the file as a v1 store would have written it
        schema.plans.drop(conn)
        conn.execute(schema.meta.update().values(value="1"))
    st.create_session(make_spec("ars_ref", trials=5))
    st.log_trial(rec(0))
    st.close()
    with TrialStore.open(db) as again:
        assert again.found_version == 1
        assert again.schema_version() == 2
        assert [t.record.outcome for t in again.current_trials()] == ["success"]
        assert again.plans() == []


def test_store_from_a_newer_version_is_refused(db):
    st = TrialStore.open(db)
    with st.engine.begin() as conn:
        conn.execute(schema.meta.update().values(value=str(schema.SCHEMA_VERSION + 1)))
    st.close()
    with pytest.raises(StoreError, match="newer than this ars-learn"):
        TrialStore.open(db)


def test_database_refuses_rows_that_bypass_validation(s):
    """The CHECK constraints are the last line of defence for writers that skip TrialRecord."""
    from sqlalchemy.exc import IntegrityError

    sid = s.session("ars_ref").session_id
    row = dict(
        record_id="x",
        session_id=sid,
        trial_index=0,
        revision=0,
        outcome="win",
        decided_by="operator",
        operator="a",
        content_hash="h",
        logged_at="t",
        logged_from="me",
    )
    with pytest.raises(IntegrityError), s.engine.begin() as conn:
        conn.execute(schema.trials.insert().values(**row))
    with s.engine.begin() as conn:
        assert conn.execute(select(schema.trials)).all() == []
