"""Progress tables (``progress.parquet``) and their conversion to dense curves.

A progress table has columns ``episode_index, frame_index, progress`` (float 0..1), optional ``points``
(int; its scale in the file metadata key ``points_scale``) and optional ``source`` (demo|rollout).
Rows are the scorer's native prediction frames only; each episode must include frame 0 and its terminal
frame, which is the episode's last frame T.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ars.common.table_meta import TableFileError, TableFileMissing, int_meta, read_table
from ars.data.curve import Curve, CurveError, densify

REQUIRED = ("episode_index", "frame_index", "progress")
FINGERPRINT_KEY = "data_fingerprint"  # table metadata: data_fingerprint() of the datasets it scored
SCALE_KEY = "points_scale"
SCALE_FIX = (
    " (the points of full progress, e.g. 1000); rewrite the table with its scale, or give it as scale=N "
    "(python -m ars.curation)"
)


def data_fingerprint(episode_fingerprints: Iterable[str]) -> str:
    """One hash of the datasets' per-episode fingerprints, in global episode order (16 hex digits)."""
    h = hashlib.sha256()
    for fp in episode_fingerprints:
        h.update(str(fp).encode() + b"\n")
    return h.hexdigest()[:16]


def catalog_fingerprint(catalog: Any) -> str:
    """:func:`data_fingerprint` of every episode of an ``EpisodeCatalog`` (all its datasets)."""
    keys = sorted(catalog.keys(), key=lambda k: k.index)
    return data_fingerprint(catalog.part(k).episode_fingerprint(k.local_index) for k in keys)


def read(path: Path) -> tuple[pd.DataFrame, int | None]:
    """Read a progress table and its points scale (None when absent). Errors name the file and column: a
    missing file raises FileNotFoundError (:class:`TableFileMissing`), anything else CurveError."""
    try:
        df, meta = read_table(path, "progress table")
        missing = [c for c in REQUIRED if c not in df.columns]
        if missing:
            raise CurveError(f"{path}: missing column(s) {missing}; a progress table needs {list(REQUIRED)}")
        scale = int_meta(path, meta, SCALE_KEY, lo=1, fix=SCALE_FIX) if "points" in df.columns else None
    except TableFileMissing:
        raise
    except TableFileError as e:
        raise CurveError(str(e)) from None
    if "points" in df.columns and scale is None:
        raise CurveError(
            f"{path}: has a 'points' column but no '{SCALE_KEY}' in its metadata; pass scale= or "
            "rewrite it with the scale"
        )
    return df, scale


def to_curves(
    df: pd.DataFrame,
    scale: int | None = None,
    outcomes: dict[int, bool | None] | None = None,
    sources: dict[int, str] | None = None,
) -> list[Curve]:
    """Dense curves, one per episode, each over frames 0..max(frame_index) of that episode.

    ``sources`` overrides the table's ``source`` column (default "rollout"); ``outcomes`` gives labels.
    Points are kept when every episode's native points interpolate to whole points at every frame (dense
    native predictions, as ARS writes); otherwise all curves are compared in floats.
    """
    curves = []
    has_points = "points" in df.columns
    numeric = ["episode_index", "frame_index", "progress"] + (["points"] if has_points else [])
    for col in numeric:
        if not pd.api.types.is_numeric_dtype(df[col]) or pd.api.types.is_bool_dtype(df[col]):
            raise CurveError(f"column {col!r} must be numeric, got dtype {df[col].dtype}")
    for col in ("episode_index", "frame_index"):
        if not np.all(np.mod(df[col].to_numpy(dtype=np.float64), 1) == 0):
            raise CurveError(f"column {col!r} must hold whole numbers (original frame/episode indices)")
    for ep, g in df.sort_values(["episode_index", "frame_index"]).groupby("episode_index", sort=True):
        ep = int(ep)
        frames = g["frame_index"].to_numpy(dtype=np.int64)
        if frames.size and frames[0] != 0:
            raise CurveError(f"episode {ep}: native predictions must include frame 0 (first is {frames[0]})")
        last = int(frames[-1])
        try:
            progress = densify(frames, g["progress"].to_numpy(dtype=np.float64), last)
            points = None
            if has_points:
                points = densify(frames, g["points"].to_numpy(dtype=np.float64), last, integer=True)
        except CurveError as e:
            raise CurveError(f"episode {ep}: {e}") from None
        if sources and ep in sources:
            source = sources[ep]
        elif "source" in g.columns:
            if g["source"].nunique() > 1:
                raise CurveError(f"episode {ep}: rows disagree on source {sorted(set(g['source']))}")
            source = str(g["source"].iloc[0])
        else:
            source = "rollout"
        curves.append(
            Curve(
                ep, progress, points, scale if points is not None else None, source, (outcomes or {}).get(ep)
            )
        )
    return curves
