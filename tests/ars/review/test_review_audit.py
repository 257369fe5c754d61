"""Reviewed curves as ARS audit candidates: exported from the review store, audited with
``curation=ars_audit`` (ARS with the sim_oracle TEST DOUBLE), and after a new correction only the
corrected episode is scored again."""

from __future__ import annotations

import pandas as pd
import pytest
from review_run import curate

from ars.curation.review_store import NewDecision
from ars.review.__main__ import open_review
from ars.review.export import main as export


def _cached(cache):
    return {p.name: p.stat().st_mtime_ns for p in cache.rglob("*-*.json")}


@pytest.mark.slow
def test_only_episodes_whose_candidate_changed_are_rescored(curated, tiny_data, tmp_path):
    _, _, run = curated
    db, table = tmp_path / "review.db", tmp_path / "reviewed.parquet"
    data, store = open_review(run, str(db))
    rollouts = sorted(i for i, v in data.episodes.items() if v.points is not None)
    a, b = (data.episodes[i] for i in rollouts[:2])

    def correct(v, value):
        seg = [dict(start=0, end=v.last_frame, start_value=0, end_value=value)]
        store.add(NewDecision(v.dataset, v.local_index, v.fingerprint, "correct", "ann", segments=seg))

    correct(a, 900)
    assert export([f"run={run}", f"db={db}", f"out={table}"]) == 0
    cand = pd.read_parquet(table)
    assert sorted(cand.episode_index.unique()) == rollouts
    last = cand[cand.episode_index == a.index].sort_values("frame_index").progress.iloc[-1]
    assert last == 0.9  # the correction, not the scorer's curve

    audit = [
        "curation=ars_audit",
        "curation.scorer.params.candidate_scorer=null",
        f"curation.scorer.params.candidate_file={table}",
    ]
    _, first = curate(tiny_data, tmp_path, *audit)
    assert first["n_failed_episodes"] == 0
    cache = tmp_path / "score_cache"
    before = _cached(cache)
    assert len(before) == len(rollouts)

    correct(b, 800)  # a second correction, re-exported to the same file
    assert export([f"run={run}", f"db={db}", f"out={table}"]) == 0
    curate(tiny_data, tmp_path, *audit)
    after = _cached(cache)
    new = sorted(set(after) - set(before))
    assert len(new) == 1 and new[0].startswith(f"{b.local_index:06d}-")
    assert all(after[name] == stamp for name, stamp in before.items())  # the others were not rescored

    from ars.review.run_data import RunData

    audited = RunData.load(tmp_path / "run")  # the review page finds the audit's details in the cache
    assert all(v.events for v in audited.episodes.values() if v.points is not None and v.source == "rollout")
