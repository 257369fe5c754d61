"""The curate stage in-process: episodes whose scorer failed are left out of the pool and counted.

Uses a TEST DOUBLE scorer (scripted, no model) registered for the test only.
"""

import json

import pandas as pd
from factories import curate_on_fixture
from test_batch import ScriptedScorer

from ars.scorers import SCORERS


def test_failed_rollouts_are_left_out_and_counted(tiny_data, tmp_path, monkeypatch):
    monkeypatch.setitem(SCORERS, "scripted_test_double", lambda **kw: ScriptedScorer(fail={3}))
    overrides = ["curation.scorer.name=scripted_test_double", "curation.min_completion=0.5"]
    _, result = curate_on_fixture(tiny_data, tmp_path, overrides)
    assert result["failed_episodes"] == [3] and result["n_failed_episodes"] == 1
    sel = pd.read_parquet(tmp_path / "run" / "curate" / "selection.parquet")
    assert 3 not in set(sel.episode_index)
    assert set(sel[sel.source == "rollout"].episode_index) == {2}
    lines = [json.loads(x) for x in (tmp_path / "run" / "curate" / "scores.jsonl").read_text().splitlines()]
    assert [x["status"] for x in lines] == ["ok", "failed", "ok"]
    assert "Rollouts whose scorer failed (left out): 1" in result["markdown"]


def test_a_curation_below_min_completion_stops_with_the_counts_and_reasons(tiny_data, tmp_path, monkeypatch):
    import pytest

    from ars.scoring.errors import CurationIncomplete

    monkeypatch.setitem(SCORERS, "scripted_test_double", lambda **kw: ScriptedScorer(fail={3}))
    with pytest.raises(
        CurationIncomplete, match=r"only 2 of 3 episodes.*1x RuntimeError: endpoint timed out"
    ):
        curate_on_fixture(tiny_data, tmp_path, ["curation.scorer.name=scripted_test_double"])
    assert not (tmp_path / "run" / "curate" / "selection.parquet").exists()  # nothing to train on
    assert (tmp_path / "run" / "curate" / "scores.jsonl").is_file()  # what failed, to look at
    assert set(pd.read_parquet(tmp_path / "run" / "curate" / "progress.parquet").episode_index) == {2, 4}


def test_progress_diagnostics_of_the_scored_rollouts():
    """app:progress-diagnostics in the curate summary: zero-increment chunks (H = 2) and, by outcome
    label, non-increasing intervals on successes and increasing intervals on failures."""
    import numpy as np

    from ars.data.curve import Curve
    from ars.scoring.stage_curate import progress_diagnostics

    ok = Curve(0, np.array([0.0, 0.5, 0.5, 0.5, 1.0]), source="rollout", outcome=True)  # chunks 0.5,0,0.5
    bad = Curve(1, np.array([0.0, 0.2, 0.1, 0.1]), source="rollout", outcome=False)  # chunks 0.1,-0.1
    demo = Curve(2, np.zeros(5), source="demo", outcome=True)  # demos are not diagnosed
    d = progress_diagnostics([ok, bad, demo], horizon=2)
    assert d["candidate_chunks"] == 5 and d["zero_increment_chunks"] == 1 / 5
    assert d["success_non_increasing_intervals"] == 2 / 4  # 0.5->0.5, 0.5->0.5
    assert d["failure_increasing_intervals"] == 1 / 3  # 0->0.2
    assert progress_diagnostics([], 2)["zero_increment_chunks"] is None
