"""Read and validate a semantic-mismatch predictions file into :class:`~ars.metrics.series.Pair` s.

Columns (one row per native prediction):

* ``pair_id`` – one video; ``instruction`` – ``correct`` or ``mismatch``; ``frame_index`` – original
  frame index (int >= 0); ``progress`` – float (0..1, or [-1, 1] for SOLE-R1's signed convention).
* optional ``points`` – native integers; a series whose points are all non-null is evaluated in them,
  one whose points are all null in floats. Their scale comes from a ``scale`` column (constant per
  series), else the parquet metadata key ``points_scale``, else 1000 (ARS); progress must equal
  points / scale, so a wrong scale is caught rather than silently used.
* optional ``n_frames`` (T + 1) or ``terminal_frame`` (T), constant per pair: the terminal frame each series
  must include. Without them, T is a series' largest frame_index and both series of a pair must agree.

Every (pair_id, instruction) series must include frame 0 and T >= 1, and each pair_id needs both.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ars.common.table_meta import TableFileError, int_meta, read_table
from ars.metrics.series import MetricsInputError, Pair, Series

REQUIRED = ("pair_id", "instruction", "frame_index", "progress")
INSTRUCTIONS = ("correct", "mismatch")
OPTIONAL = ("points", "scale", "n_frames", "terminal_frame")
SCALE_KEY = "points_scale"
DEFAULT_SCALE = 1000  # ARS points


def read(path: Path) -> tuple[pd.DataFrame, int | None]:
    """The predictions table and its metadata points scale (None when the metadata has none)."""
    try:
        df, meta = read_table(path, "predictions file", fix="; pass predictions=FILE.parquet")
        return df, int_meta(path, meta, SCALE_KEY)
    except TableFileError as e:
        raise MetricsInputError(str(e)) from None


def _whole_column(df: pd.DataFrame, col: str, *, nullable: bool = False) -> None:
    s = df[col]
    if not pd.api.types.is_numeric_dtype(s) or pd.api.types.is_bool_dtype(s):
        raise MetricsInputError(f"column {col!r} must be numeric, got dtype {s.dtype}")
    v = s.to_numpy(dtype=np.float64, na_value=np.nan)
    if not nullable and np.isnan(v).any():
        raise MetricsInputError(f"column {col!r} has null values; fill every row")
    v = v[~np.isnan(v)]
    if not np.all(np.isfinite(v)) or not np.all(np.mod(v, 1) == 0):
        raise MetricsInputError(f"column {col!r} must hold whole numbers")


def _check_columns(df: pd.DataFrame) -> None:
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise MetricsInputError(
            f"predictions are missing column(s) {missing}; need {list(REQUIRED)} (+ optional points, scale, "
            "n_frames or terminal_frame)"
        )
    if df.empty:
        raise MetricsInputError("predictions file has no rows")
    if df["pair_id"].isna().any():
        raise MetricsInputError("column 'pair_id' has null values; give every row its pair")
    inst = df["instruction"]
    bad = sorted({repr(v) for v in inst if not isinstance(v, str) or v not in INSTRUCTIONS})
    if bad:
        raise MetricsInputError(
            f"column 'instruction' has value(s) {', '.join(bad[:5])}; accepted: {', '.join(INSTRUCTIONS)}"
        )
    _whole_column(df, "frame_index")
    if (df["frame_index"] < 0).any():
        raise MetricsInputError("column 'frame_index' has negative values; use original frame indices 0..T")
    if not pd.api.types.is_numeric_dtype(df["progress"]) or pd.api.types.is_bool_dtype(df["progress"]):
        raise MetricsInputError(f"column 'progress' must be numeric, got dtype {df['progress'].dtype}")
    for col in ("points", "scale"):
        if col in df.columns:
            _whole_column(df, col, nullable=True)
    for col in ("n_frames", "terminal_frame"):
        if col in df.columns:
            _whole_column(df, col)
    dup = df.duplicated(["pair_id", "instruction", "frame_index"])
    if dup.any():
        r = df[dup].iloc[0]
        raise MetricsInputError(
            f"pair {r['pair_id']} ({r['instruction']}): frame {int(r['frame_index'])} appears "
            "twice; keep one prediction per frame"
        )


def _constant(g: pd.DataFrame, col: str, name: str) -> int | None:
    vals = g[col].dropna().unique()
    if len(vals) > 1:
        raise MetricsInputError(
            f"{name}: column {col!r} takes several values {sorted(vals)[:5]}; one per series"
        )
    return int(vals[0]) if len(vals) else None


def _terminal(g: pd.DataFrame, name: str) -> int | None:
    """T named by n_frames / terminal_frame for this series, or None when the file has neither."""
    t_from_n = _constant(g, "n_frames", name) - 1 if "n_frames" in g.columns else None
    t = _constant(g, "terminal_frame", name) if "terminal_frame" in g.columns else None
    if t is not None and t_from_n is not None and t != t_from_n:
        raise MetricsInputError(f"{name}: terminal_frame {t} != n_frames - 1 = {t_from_n}")
    return t if t is not None else t_from_n


def _series(g: pd.DataFrame, name: str, meta_scale: int | None) -> Series:
    g = g.sort_values("frame_index")
    frames = g["frame_index"].to_numpy(dtype=np.float64).astype(np.int64)
    if frames[0] != 0:
        raise MetricsInputError(
            f"{name}: native predictions must include frame 0 (first is {frames[0]}); score frame 0 too"
        )
    terminal = _terminal(g, name)
    if terminal is not None and frames[-1] > terminal:
        raise MetricsInputError(
            f"{name}: frame {frames[-1]} lies past the terminal frame {terminal} named by n_frames / "
            "terminal_frame; fix those columns or drop the frame"
        )
    if terminal is not None and frames[-1] != terminal:
        raise MetricsInputError(
            f"{name}: native predictions must include the terminal frame {terminal} (last is {frames[-1]}); "
            "score the last frame too"
        )
    points = scale = None
    if "points" in g.columns:
        raw = g["points"].to_numpy(dtype=np.float64, na_value=np.nan)
        nulls = int(np.isnan(raw).sum())
        if 0 < nulls < raw.size:
            raise MetricsInputError(
                f"{name}: points are null on {nulls} of {raw.size} rows; give points on every row of a "
                "series or on none"
            )
        if nulls == 0:
            points = raw.astype(np.int64)
            col_scale = _constant(g, "scale", name) if "scale" in g.columns else None
            if col_scale is not None and meta_scale is not None and col_scale != meta_scale:
                raise MetricsInputError(
                    f"{name}: scale column says {col_scale} but metadata {SCALE_KEY} says {meta_scale}"
                )
            scale = next((v for v in (col_scale, meta_scale) if v is not None), DEFAULT_SCALE)
    return Series(frames, g["progress"].to_numpy(dtype=np.float64), points, scale, name)


def to_pairs(df: pd.DataFrame, meta_scale: int | None = None) -> list[Pair]:
    """Validate the table and build one Pair per pair_id (sorted by pair_id)."""
    # an optional column written with nulls only (e.g. points for a float predictor) is as good as absent
    df = df.drop(columns=[c for c in OPTIONAL if c in df.columns and df[c].isna().all()])
    _check_columns(df)
    have = df.groupby("pair_id", sort=True)["instruction"].agg(lambda s: set(s))
    lacking = [(pid, sorted(set(INSTRUCTIONS) - got)) for pid, got in have.items() if set(INSTRUCTIONS) - got]
    if lacking:
        shown = ", ".join(f"{pid} (no {'/'.join(m)})" for pid, m in lacking[:5])
        raise MetricsInputError(
            f"{len(lacking)} pair(s) lack one of the two instructions: {shown}; each pair_id needs both "
            "correct and mismatch predictions (drop the incomplete pairs or score them)"
        )
    groups = {key: g for key, g in df.groupby(["pair_id", "instruction"], sort=True)}
    pairs = []
    for pid in have.index:
        s = {inst: _series(groups[(pid, inst)], f"pair {pid} ({inst})", meta_scale) for inst in INSTRUCTIONS}
        pairs.append(Pair(pid, s["correct"], s["mismatch"]))
    return pairs


def load(path: Path) -> list[Pair]:
    """:func:`read` then :func:`to_pairs`."""
    df, scale = read(path)
    return to_pairs(df, scale)
