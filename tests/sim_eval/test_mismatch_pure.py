"""Semantic-mismatch benchmark: the pure parts (pair draws, frame selection, the expert's carry height,
prediction rows and the scorer table)."""

import json
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from sim_eval.maniskill.objects import BENCHMARK_SHAPES, SHAPES, catalogue
from sim_eval.mismatch.evaluate import prediction_rows, predictions_frame, split_args, table
from sim_eval.mismatch.expert_plan import CARRY_MARGIN, benchmark_plan, carry_height
from sim_eval.mismatch.frames import advancing_steps, select_frames
from sim_eval.mismatch.pairs import N_OBJECT_TYPES, all_object_types, pair_spec

EYE, TARGET = (0.3, 0.26, 0.4), (-0.06, 0.0, 0.05)


def test_pairs_are_reproducible_and_name_the_other_visible_object():
    a, b = pair_spec(0, 3, 0, EYE, TARGET), pair_spec(0, 3, 0, EYE, TARGET)
    assert a == b and pair_spec(0, 3, 1, EYE, TARGET) != a and pair_spec(1, 3, 0, EYE, TARGET) != a
    for pid in range(40):
        s = pair_spec(0, pid, 0, EYE, TARGET)
        e = s.episode
        assert e.target_name != e.other_name
        assert e.target_name in s.correct_instruction and e.other_name in s.mismatch_instruction
        assert e.other_name not in s.correct_instruction.replace(e.target_name, "")
        assert np.abs(np.subtract(s.appearance.eye, EYE)).max() <= 0.025  # camera jitter
    assert N_OBJECT_TYPES == 25 and len(all_object_types()) == 25
    assert "blue tall cylinder" in all_object_types()
    assert set(SHAPES) < set(BENCHMARK_SHAPES)  # the demo catalogue (and its draws) is unchanged
    with pytest.raises(ValueError, match="known: benchmark, demo"):
        catalogue("nope")


def test_only_advancing_steps_are_kept_and_spread_evenly():
    n = 10
    tcp, obj, fingers = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 2))
    tcp[1:4, 0] = [0.01, 0.02, 0.03]  # moves at steps 1..3
    tcp[4:, 0] = 0.03  # then holds still at 4..6 while ...
    fingers[5:, :] = 0.002  # ... the fingers close at step 5
    tcp[7:, 0] = 0.031  # a 1 mm creep at 7 is not progress ...
    obj[9, 2] = 0.01  # ... the object rising at 9 is
    assert advancing_steps(tcp, fingers, obj) == [0, 1, 2, 3, 5, 9]
    assert select_frames(list(range(64)), 32) == list(range(0, 64, 2)) + [63]
    assert select_frames([0, 1, 2], 32) == [0, 1, 2]
    with pytest.raises(ValueError):
        select_frames([0, 1], 1)


def test_the_carried_object_clears_the_other_one_and_the_plan_ends_at_release():
    tall, cube = BENCHMARK_SHAPES["tall cylinder"], BENCHMARK_SHAPES["cube"]
    z = carry_height(tall, tall)
    assert z - tall.rest_z >= 2 * tall.rest_z + CARRY_MARGIN - 1e-9  # bottom of the carried one above the top
    assert carry_height(cube, cube) == 0.16  # small objects: the demo's safe height
    plan = benchmark_plan(cube, tall)
    assert plan[-1].label == "release"  # nothing after the release advances the task
    heights = {s.label: s.z for s in plan if hasattr(s, "z")}
    assert heights["approach"] == heights["lift"] == heights["transport"] == carry_height(cube, tall)


def test_prediction_rows_keep_native_frames_and_points():
    score = SimpleNamespace(frames=[0, 5, 9], progress=[0.0, 0.25, 1.0], points=[0, 250, 1000], scale=1000)
    rows = prediction_rows(7, "mismatch", score, 10)
    df = predictions_frame(rows)
    assert df.frame_index.tolist() == [0, 5, 9] and df.points.tolist() == [0, 250, 1000]
    assert set(df.instruction) == {"mismatch"} and df.n_frames.iloc[0] == 10
    plain = predictions_frame(
        prediction_rows(
            1, "correct", SimpleNamespace(frames=[0, 1], progress=[0, 1], points=None, scale=None), 2
        )
    )
    assert plain.points.isna().all()


def test_table_lists_every_scorer_side_by_side(tmp_path):
    for name, voc in (("ars", 0.99), ("privileged", 0.9)):
        (tmp_path / name).mkdir()
        m = {"voc": voc, "fpsr": 0.5, "cmpg": 0.4, "epcr": 0.8, "n_pairs": 3, "scorer": name}
        (tmp_path / name / "metrics.json").write_text(json.dumps(m))
    md, df = table(tmp_path)
    assert df.method.tolist() == ["ars", "privileged"] and "| ars | 0.990 | 0.500 | 0.400 |" in md
    assert split_args(["scorer=ars", "vlm=x", "size=2", "curation.concurrency=4"]) == (
        {"scorer": "ars", "size": "2"},
        ["vlm=x", "curation.concurrency=4"],
    )
    assert isinstance(df, pd.DataFrame)
