"""The distilled rows' preparation (``sim_eval.benchmark_distill``) on the tiny fixture rollouts: the teacher
table is the privileged scorer's curves with the data fingerprint (and is reused, with its cost, when it
matches), and the model's curves are the ``distilled`` scorer's. Rendering and training run in
``make benchmark`` only (tests/ars/distill covers training)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from factories import CAMERA, save_tiny_model

from ars.common.table_meta import read_table
from ars.data import progress_table
from sim_eval import benchmark_distill as bd


def test_the_teacher_table_is_privileged_progress_and_is_reused_when_the_data_matches(tiny_data, tmp_path):
    from ars.scorers.privileged import PrivilegedScorer

    table = tmp_path / "teacher.parquet"
    spent = bd.write_teacher_table(Path(tiny_data["rollouts"]), CAMERA, table, progress=False)
    df, _ = progress_table.read(table)
    meta = read_table(table, "progress table")[1]
    catalog = bd._catalog(Path(tiny_data["rollouts"]), CAMERA)
    assert meta["data_fingerprint"] == progress_table.catalog_fingerprint(catalog)
    for k in catalog.keys():
        s = PrivilegedScorer().score(catalog.open(k))
        got = df[df.episode_index == k.index].sort_values("frame_index")
        np.testing.assert_array_equal(got.progress.to_numpy(), s.progress)
    catalog.close()
    before = table.stat().st_mtime_ns
    again = bd.write_teacher_table(Path(tiny_data["rollouts"]), CAMERA, table, progress=False)
    assert table.stat().st_mtime_ns == before and again == round(spent, 2)  # reused: its cost kept


def test_model_curves_are_the_distilled_scorers(tiny_data, tmp_path):
    from ars.scorers.distilled import DistilledScorer

    save_tiny_model(tmp_path / "model")
    curves = bd.model_curves(tmp_path / "model", Path(tiny_data["rollouts"]), CAMERA, progress=False)
    assert sorted(curves) == [0, 1, 2]
    catalog = bd._catalog(Path(tiny_data["rollouts"]), CAMERA)
    s = DistilledScorer(str(tmp_path / "model")).score(catalog.open(catalog.keys()[1]))
    catalog.close()
    np.testing.assert_array_equal(curves[1][0], s.progress)
    np.testing.assert_array_equal(curves[1][1], s.extra["uncertainty"])
