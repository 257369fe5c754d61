"""External reward-model curves imported from a file: native frames kept, each model's output convention
(ars.metrics.normalization), integer points only when the whole file is whole, named failures."""

import math
import re

import pandas as pd
import pytest
from baseline_helpers import trajectory

from ars.scorers import ScorerParamsError, make_scorer

ROBOMETER_FRAMES = [0, 2, 3, 5, 6, 8, 9, 11]  # 8 sampled frames, first and last included


def _write(tmp_path, rows, name="pred.parquet"):
    path = tmp_path / name
    df = pd.DataFrame(rows)
    df.to_csv(path, index=False) if name.endswith(".csv") else df.to_parquet(path)
    return str(path)


def _rows(frames, values, episode=0, column="raw"):
    return [
        {"episode_index": episode, "frame_index": f, column: v} for f, v in zip(frames, values, strict=True)
    ]


def test_robometer_keeps_its_sparse_native_frames(tmp_path):
    values = [0.0, 0.1, 0.15, 0.4, 0.5, 0.7, 0.8, 0.95]
    file = _write(tmp_path, _rows(ROBOMETER_FRAMES[::-1], values[::-1]))  # row order does not matter
    score = make_scorer("external", file=file, model="robometer").score(trajectory(12))
    assert score.status == "ok" and score.frames == ROBOMETER_FRAMES and score.progress == values
    assert score.points is None and score.provenance["convention"] == "robometer"
    assert score.provenance["sha256"] and score.extra["raw"] == values


def test_r2vlm_percent_outputs_are_divided_and_keep_points(tmp_path):
    file = _write(tmp_path, _rows([0, 6, 11], [0, 40, 100]) + _rows([0, 3], [0, 55], episode=1))
    scorer = make_scorer("external", file=file, model="r2vlm")
    score = scorer.score(trajectory(12))
    assert score.progress == [0.0, 0.4, 1.0] and score.points == [0, 40, 100] and score.scale == 100
    assert scorer.score(trajectory(4, index=1)).points == [0, 55]


def test_points_are_dropped_for_every_episode_when_the_file_has_decimals(tmp_path):
    file = _write(tmp_path, _rows([0, 11], [0, 100]) + _rows([0, 3], [0, 55.5], episode=1))
    scorer = make_scorer("external", file=file, model="r2vlm")
    assert scorer.score(trajectory(12)).points is None and scorer.score(trajectory(4, index=1)).points is None
    assert scorer.score(trajectory(4, index=1)).progress == [0.0, 0.555]


def test_sole_r1_uses_the_affine_convention_and_refuses_the_signed_one(tmp_path):
    file = _write(tmp_path, _rows([0, 5, 11], [0, -20, 60]))
    score = make_scorer("external", file=file, model="sole_r1").score(trajectory(12))
    assert score.progress == [0.5, 0.4, 0.8] and score.points == [100, 80, 160] and score.scale == 200
    with pytest.raises(ScorerParamsError, match="convention=sole_r1_affine"):
        make_scorer("external", file=file, model="sole_r1", convention="sole_r1")


def test_topreward_logprobs_use_the_linear_convention(tmp_path):
    file = _write(tmp_path, _rows([0, 11], [-45.0, -0.3]))
    score = make_scorer("external", file=file, model="topreward").score(trajectory(12))
    assert score.progress == pytest.approx([0.0, 0.99]) and score.extra["clipped"] == 1
    prob = make_scorer("external", file=file, model="topreward", convention="topreward_prob")
    assert prob.score(trajectory(12)).progress == pytest.approx([math.exp(-45.0), math.exp(-0.3)])


def test_progress_column_is_used_as_given_from_csv_keyed_by_dataset(tmp_path):
    rows = [
        {"dataset": "memory", "dataset_episode_index": 0, "frame_index": f, "progress": p}
        for f, p in ((0, 0.0), (7, 0.3), (11, 0.9))
    ]
    scorer = make_scorer("external", file=_write(tmp_path, rows, "pred.csv"))
    score = scorer.score(trajectory(12))
    assert score.status == "ok" and score.frames == [0, 7, 11] and score.progress == [0.0, 0.3, 0.9]
    assert scorer.provenance()["column"] == "progress" and scorer.provenance()["convention"] is None


@pytest.mark.parametrize(
    "rows, match",
    [
        (_rows([0, 5], [0.0, 0.5]), "must include frame 0 and the last frame 11"),
        (_rows([2, 11], [0.0, 0.5]), "must include frame 0 and the last frame 11"),
        (_rows([0, 5, 5, 11], [0.0, 0.2, 0.3, 0.5]), "frame 5 appears twice"),
        (_rows([0, 11], [0.0, 1.5]), r"raw output .*1\.5.* is outside \[0, 1\]"),
        (_rows([0, 11], [0.0, 1.0], episode=7), "no predictions for memory episode 0 in pred.parquet"),
    ],
)
def test_bad_episode_rows_give_a_named_failed_score(tmp_path, rows, match):
    score = make_scorer("external", file=_write(tmp_path, rows), model="robometer").score(trajectory(12))
    assert score.status == "failed" and score.frames == [] and re.search(match, score.error)


def test_progress_outside_0_1_hints_at_the_raw_column(tmp_path):
    file = _write(tmp_path, _rows([0, 11], [0, 80], column="progress"))
    score = make_scorer("external", file=file).score(trajectory(12))
    assert score.status == "failed" and "a column 'raw' with curation.scorer.params.model set" in score.error


@pytest.mark.parametrize(
    "params, match",
    [
        ({"file": None}, "set curation.scorer.params.file=PATH"),
        ({"file": "/no/such.parquet"}, "file='/no/such.parquet' not found"),
        ({"model": "gpt"}, "model='gpt' is unknown; known models: lrm, r2vlm, robometer, sole_r1, topreward"),
        ({"convention": "minmax"}, "convention='minmax' is unknown"),
        ({"column": "score"}, "column 'score' missing"),
        ({}, "raw values .* need their output convention: set curation.scorer.params.model"),
        ({"column": "progress", "convention": "r2vlm"}, "'progress' column is used as given"),
    ],
)
def test_bad_params_name_the_key(tmp_path, params, match):
    file = _write(tmp_path, [{**r, "progress": r["raw"]} for r in _rows([0, 11], [0.0, 1.0])])
    with pytest.raises(ScorerParamsError, match=match):
        make_scorer("external", **{"file": file, **params})
