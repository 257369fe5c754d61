"""Progress tables: densification, points, bad tables, and the ``python -m ars.curation`` CLI."""

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from ars.common import atomic
from ars.curation.__main__ import main
from ars.curation.rule_config import RuleConfig
from ars.curation.rules import select
from ars.data import progress_table
from ars.data.curve import CurveError, densify


def write(tmp_path, df, scale=None):
    path = tmp_path / "progress.parquet"
    atomic.write_parquet(path, df, {"points_scale": str(scale)} if scale else None)
    return path


def test_sparse_native_frames_are_interpolated():
    df = pd.DataFrame({"episode_index": [0, 0, 0], "frame_index": [0, 2, 4], "progress": [0.0, 0.5, 0.5]})
    (c,) = progress_table.to_curves(df)
    assert np.allclose(c.progress, [0.0, 0.25, 0.5, 0.5, 0.5])


def test_points_that_interpolate_exactly_stay_integers(tmp_path):
    df = pd.DataFrame(
        {"episode_index": [0, 0], "frame_index": [0, 2], "progress": [0.0, 0.002], "points": [0, 2]}
    )
    df2, scale = progress_table.read(write(tmp_path, df, 1000))
    (c,) = progress_table.to_curves(df2, scale)
    assert c.points.tolist() == [0, 1, 2] and c.scale == 1000


def test_sparse_points_fall_back_to_floats_instead_of_rounding_into_steps():
    # 500 -> 501 over 30 frames: rounding would make most 10-frame chunks flat and drop them.
    df = pd.DataFrame(
        {"episode_index": [0, 0], "frame_index": [0, 30], "progress": [0.5, 0.501], "points": [500, 501]}
    )
    curves = progress_table.to_curves(df, 1000)
    assert curves[0].points is None
    sel = select(curves, RuleConfig("zero", horizon=10))
    assert sel.summary["retained_ratio"] == 1.0 and sel.summary["units"] == "float"


def test_densify_exact_integer_interpolation():
    assert densify(np.array([0, 3, 4]), np.array([0, 300, 1000]), 4, integer=True).tolist() == [
        0,
        100,
        200,
        300,
        1000,
    ]
    assert densify(np.array([0, 3]), np.array([0, 1]), 3, integer=True) is None
    assert densify(np.array([0]), np.array([7]), 0, integer=True).tolist() == [7]


def test_points_without_scale_are_refused(tmp_path):
    df = pd.DataFrame({"episode_index": [0], "frame_index": [0], "progress": [0.0], "points": [0]})
    with pytest.raises(CurveError, match="points_scale"):
        progress_table.read(write(tmp_path, df))


def test_missing_frame_zero_names_the_episode():
    df = pd.DataFrame({"episode_index": [3, 3], "frame_index": [1, 5], "progress": [0.0, 1.0]})
    with pytest.raises(CurveError, match="episode 3: .*frame 0"):
        progress_table.to_curves(df)


def test_duplicate_frames_are_refused():
    df = pd.DataFrame({"episode_index": [0, 0, 0], "frame_index": [0, 1, 1], "progress": [0.0, 0.1, 0.2]})
    with pytest.raises(CurveError, match="strictly increasing"):
        progress_table.to_curves(df)


def test_missing_columns_are_named(tmp_path):
    with pytest.raises(CurveError, match=r"missing column\(s\) \['progress'\]"):
        progress_table.read(write(tmp_path, pd.DataFrame({"episode_index": [0], "frame_index": [0]})))


def test_cli_writes_selection_and_summary(tmp_path, capsys):
    df = pd.DataFrame(
        {
            "episode_index": [0] * 5 + [1] * 3,
            "frame_index": [0, 1, 2, 3, 4, 0, 1, 2],
            "progress": [0.0, 0.2, 0.2, 0.6, 0.6, 0.1, 0.1, 0.1],
            "source": ["rollout"] * 5 + ["demo"] * 3,
        }
    )
    src = write(tmp_path, df)
    out = tmp_path / "sel" / "selection.parquet"
    rc = main([f"progress={src}", "horizon=2", "rule=stage", "bins=2", "alpha=0.5", f"out={out}"])
    assert rc == 0
    sel = pd.read_parquet(out)
    assert list(sel.columns) == ["episode_index", "frame_index", "progress", "delta", "kept", "source"]
    roll = sel[sel.source == "rollout"]
    assert roll.frame_index.tolist() == [0, 1, 2]
    # one bin holds all three (p_t < 0.5); deltas .2 .4 .4, keep round(1.5) = 2: the two 0.4s
    assert roll.kept.tolist() == [False, True, True]
    summary = json.loads((tmp_path / "sel" / "selection.summary.json").read_text())
    assert summary["rule"] == "stage" and summary["retained_ratio"] == pytest.approx(2 / 3)
    assert sel[sel.source == "demo"].kept.all()


def test_cli_bad_rule_exits_with_named_error(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ars.curation",
            "progress=x.parquet",
            "horizon=2",
            "rule=best",
            "out=o.parquet",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert "rule='best' is unknown; choose one of: none, zero, stage" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_cli_missing_file_is_a_clear_error(tmp_path, capsys):
    rc = main([f"progress={tmp_path}/nope.parquet", "horizon=2", f"out={tmp_path}/o.parquet"])
    assert rc == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize(
    "df, match",
    [
        (
            pd.DataFrame({"episode_index": [0, 0], "frame_index": [0, 1], "progress": ["a", "b"]}),
            "'progress' must be",
        ),
        (
            pd.DataFrame({"episode_index": [0, 0], "frame_index": [0.0, 1.5], "progress": [0.0, 1.0]}),
            "whole numbers",
        ),
        (
            pd.DataFrame(
                {
                    "episode_index": [0, 0],
                    "frame_index": [0, 1],
                    "progress": [0.0, 1.0],
                    "source": ["demo", "rollout"],
                }
            ),
            "disagree on source",
        ),
    ],
)
def test_malformed_tables_are_named_errors(df, match):
    with pytest.raises(CurveError, match=match):
        progress_table.to_curves(df)


POINTS = {"episode_index": [0, 0], "frame_index": [0, 1], "progress": [0.0, 1.0], "points": [0, 1000]}


@pytest.mark.parametrize("raw", ["abc", "0", "-5", "1.5", ""])
def test_a_bad_points_scale_names_the_file_the_value_and_what_is_accepted(tmp_path, raw):
    path = tmp_path / "progress.parquet"
    atomic.write_parquet(path, pd.DataFrame(POINTS), {"points_scale": raw})
    with pytest.raises(CurveError) as err:
        progress_table.read(path)
    assert str(err.value) == (
        f"{path}: metadata points_scale={raw!r} is not a positive integer (the points of full progress, "
        "e.g. 1000); rewrite the table with its scale, or give it as scale=N (python -m ars.curation)"
    )


def test_a_bad_points_scale_is_one_error_line_of_the_cli_and_scale_overrides_it(tmp_path, capsys):
    path = tmp_path / "progress.parquet"
    atomic.write_parquet(path, pd.DataFrame(POINTS), {"points_scale": "-5"})
    args = [f"progress={path}", "horizon=1", "rule=none", f"out={tmp_path / 'sel.parquet'}"]
    assert main(args) == 2
    assert capsys.readouterr().err == (
        f"error: {path}: metadata points_scale='-5' is not a positive integer (the points of full progress, "
        "e.g. 1000); rewrite the table with its scale, or give it as scale=N (python -m ars.curation)\n"
    )
    assert main([*args, "scale=1000"]) == 0


def test_a_valid_points_scale_reads_as_before(tmp_path):
    path = tmp_path / "progress.parquet"
    atomic.write_parquet(path, pd.DataFrame(POINTS), {"points_scale": " 1000"})
    assert progress_table.read(path)[1] == 1000
