"""``python -m ars.metrics`` end to end on small hand-made predictions files, and its named errors."""

import json
import subprocess
import sys

import pandas as pd
import pytest

from ars.common import atomic
from ars.metrics.__main__ import main


def rows(pair_id, instruction, frames, progress, points=None, **extra):
    d = {
        "pair_id": pair_id,
        "instruction": instruction,
        "frame_index": frames,
        "progress": [float(p) for p in progress],
    }
    d["points"] = points if points is not None else [None] * len(frames)
    return pd.DataFrame({**d, **extra})


def hand_made() -> pd.DataFrame:
    """Pair 0 in floats, pair 1 in ARS points (scale 1000 from the file metadata)."""
    return pd.concat(
        [
            rows(0, "correct", [0, 2, 4], [0, 0.5, 1]),
            rows(0, "mismatch", [0, 2, 4], [0.1, 0.1, 0.1]),
            rows(1, "correct", [0, 1, 2, 3], [0, 0.009, 0.010, 0.4], [0, 9, 10, 400]),
            rows(1, "mismatch", [0, 3], [0, 0.001], [0, 1]),
        ],
        ignore_index=True,
    ).astype({"points": "Int64"})


def write(tmp_path, df, scale=1000):
    path = tmp_path / "predictions.parquet"
    atomic.write_parquet(path, df, {"points_scale": str(scale)} if scale else None)
    return path


def run(tmp_path, df, capsys, scale=1000):
    rc = main([f"predictions={write(tmp_path, df, scale)}", f"out={tmp_path / 'out'}"])
    return rc, capsys.readouterr()


def test_end_to_end_hand_computed(tmp_path, capsys):
    rc, cap = run(tmp_path, hand_made(), capsys)
    assert rc == 0, cap.err
    m = json.loads((tmp_path / "out" / "metrics.json").read_text())
    # VOC: both correct curves rise strictly -> 1.
    # FPSR(0): pair 0 mismatch flat -> 1; pair 1 mismatch +1 point over [0, 3] -> 0; mean 0.5.
    # EPCR(0): every correct interval rises -> 1.
    # CMPG: terminals (1 + 0.4) / 2 = 0.7, peaks (0.1 + 0.001) / 2 = 0.0505 -> 0.6495.
    assert m["voc"] == pytest.approx(1.0)
    assert m["fpsr"] == pytest.approx(0.5) and m["epcr"] == pytest.approx(1.0)
    assert m["cmpg"] == pytest.approx(0.6495)
    assert m["n_pairs"] == 2 and m["series_in_points"] == {"correct": 1, "mismatch": 1}
    assert m["points_scales"] == [1000]
    # Pair 1 correct increments 9, 1, 390 points (widths 1); thresholds 0, 0, 1, 5, 10 points.
    # eta 1e-3 and 0.005: 9 and 390 count -> 2/3, EPCR (1 + 2/3) / 2; mismatch +1 no longer counts -> FPSR 1.
    # eta 0.01: only 390 counts -> 1/3, EPCR (1 + 1/3) / 2. Pair 0's 0.5 steps count at every eta.
    expected = {
        "0": (0.5, 1.0),
        "0.0001": (0.5, 1.0),
        "0.001": (1.0, 5 / 6),
        "0.005": (1.0, 5 / 6),
        "0.01": (1.0, 2 / 3),
    }
    assert list(m["tolerance"]) == list(expected)
    for eta, (f, e) in expected.items():
        assert m["tolerance"][eta] == {"fpsr": pytest.approx(f), "epcr": pytest.approx(e)}, eta
    assert "VOC   1.000" in cap.out and "0.0001" in cap.out and "metrics.json" in cap.out


def test_without_points_the_same_curves_are_compared_in_floats(tmp_path, capsys):
    # 0.010 - 0.009 > 0.001 in floats, so pair 1's correct curve keeps all 3 intervals at eta 1e-3
    rc, cap = run(tmp_path, hand_made().drop(columns="points"), capsys, scale=None)
    assert rc == 0, cap.err
    m = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert m["tolerance"]["0.001"]["epcr"] == pytest.approx(1.0)
    assert m["series_in_points"] == {"correct": 0, "mismatch": 0}


def test_scale_column_and_default_scale(tmp_path, capsys):
    # R2VLM-style points out of 100 named per row; without any scale the default 1000 would not match
    df = pd.concat(
        [rows(0, "correct", [0, 1], [0, 0.56], [0, 56]), rows(0, "mismatch", [0, 1], [0, 0], [0, 0])]
    )
    rc, cap = run(tmp_path, df.assign(scale=100), capsys, scale=None)
    assert rc == 0 and json.loads((tmp_path / "out" / "metrics.json").read_text())["points_scales"] == [100]
    rc, cap = run(tmp_path, df, capsys, scale=None)
    assert rc == 2 and "points / scale = 56 / 1000" in cap.err


def test_module_entry_point(tmp_path):
    path = write(tmp_path, hand_made())
    r = subprocess.run(
        [sys.executable, "-m", "ars.metrics", f"predictions={path}", f"out={tmp_path / 'o'}"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert set(json.loads((tmp_path / "o" / "metrics.json").read_text())) >= {
        "voc",
        "fpsr",
        "epcr",
        "cmpg",
        "tolerance",
    }


def test_string_pair_ids_and_all_null_points(tmp_path, capsys):
    # a float predictor whose file still has an all-null points column; pair ids are strings
    df = pd.concat([rows("b", "correct", [0, 1], [0, 1]), rows("b", "mismatch", [0, 1], [0.3, 0.2])])
    rc, cap = run(tmp_path, df.assign(points=None), capsys, scale=None)
    assert rc == 0, cap.err
    m = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert (m["voc"], m["fpsr"], m["epcr"], m["cmpg"]) == (1.0, 1.0, 1.0, pytest.approx(0.7))  # 1 - 0.3


def test_package_imports_neither_torch_nor_lerobot():
    code = "import sys, ars.metrics, ars.metrics.table, ars.metrics.diagnostics, ars.metrics.normalization; "
    code += "print(sorted(m for m in ('torch', 'lerobot', 'mani_skill', 'sapien') if m in sys.modules))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stderr


def _with(df, mask, **changes):
    df = df.copy()
    for col, v in changes.items():
        df.loc[mask, col] = v
    return df


BASE = hand_made()
M0 = (BASE["pair_id"] == 0) & (BASE["instruction"] == "mismatch")


@pytest.mark.parametrize(
    "df, message",
    [
        (
            BASE[~(M0 & (BASE["frame_index"] == 0))],
            "pair 0 (mismatch): native predictions must include frame 0",
        ),
        (
            BASE[~(M0 & (BASE["frame_index"] == 4))],
            "pair 0: correct predictions end at frame 4 but mismatch ones at 2",
        ),
        (
            BASE.assign(n_frames=5)[lambda d: ~((d["pair_id"] == 0) & (d["frame_index"] == 4))],
            "terminal frame 4",
        ),
        (BASE.assign(n_frames=4), "lies past the terminal frame 3"),
        (_with(BASE, M0, instruction="wrong"), "column 'instruction' has value(s) 'wrong'"),
        (BASE.drop(columns="frame_index"), "missing column(s) ['frame_index']"),
        (BASE[~M0], "1 pair(s) lack one of the two instructions: 0 (no mismatch)"),
        (BASE[BASE["instruction"] == "correct"], "2 pair(s) lack"),
        (pd.concat([BASE, BASE.iloc[:1]]), "pair 0 (correct): frame 0 appears twice"),
        (_with(BASE, BASE.index == 11, points=pd.NA), "pair 1 (mismatch): points are null on 1 of 2 rows"),
        (_with(BASE, M0, progress=float("nan")), "pair 0 (mismatch): progress has NaN"),
        (_with(BASE.astype({"frame_index": float}), BASE.index == 1, frame_index=1.5), "whole numbers"),
        (BASE.iloc[:0], "no rows"),
    ],
    ids=[
        "no-frame-0",
        "no-terminal",
        "no-terminal-n_frames",
        "past-terminal",
        "bad-instruction",
        "missing-column",
        "pair-lacks-mismatch",
        "pairs-lack-mismatch",
        "duplicate-frame",
        "partial-points",
        "nan-progress",
        "fractional-frame",
        "empty",
    ],
)
def test_named_errors_exit_2_with_one_line(tmp_path, capsys, df, message):
    rc, cap = run(tmp_path, df.reset_index(drop=True), capsys)
    assert rc == 2
    assert cap.err.startswith("error: ") and message in cap.err, cap.err
    assert len(cap.err.strip().splitlines()) == 1 and "Traceback" not in cap.err
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_missing_file_and_bad_arguments(tmp_path, capsys):
    assert main([f"predictions={tmp_path / 'nope.parquet'}", f"out={tmp_path}"]) == 2
    assert "does not exist" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main([f"predictions={tmp_path / 'x.parquet'}"])
    assert e.value.code == 2 and "missing required key out=" in capsys.readouterr().err
