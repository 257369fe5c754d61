"""Progress tables (``progress.parquet``) and their conversion to dense curves.

A progress table has columns ``episode_index, frame_index, progress`` (float 0..1), optional ``points``
(int; its scale in the file metadata key ``points_scale``) and optional ``source`` (demo|rollout).
Rows are the scorer's native prediction frames only; each episode must include frame 0 and its terminal
frame, which is the episode's last frame T.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ars.data.curve import Curve, CurveError, densify

REQUIRED = ("episode_index", "frame_index", "progress")
SCALE_KEY = "points_scale"


def points_scale(path: Path, raw: str) -> int:
    """The ``points_scale`` metadata value as a positive integer; raises CurveError naming the file."""
    try:
        scale = int(raw)
    except ValueError:
        scale = 0
    if scale < 1:
        raise CurveError(
            f"{path}: metadata {SCALE_KEY}={raw!r} is not a positive integer (the points of full progress, "
            "e.g. 1000); rewrite the table with its scale, or give it as scale=N (python -m ars.curation)"
        )
    return scale


def read(path: Path) -> tuple[pd.DataFrame, int | None]:
    """Read a progress table and its points scale (None when absent). Errors name the file and column."""
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"progress table {path} does not exist")
    try:
        table = pq.read_table(path)
    except Exception as e:  # noqa: BLE001 - pyarrow raises several types for corrupt files
        raise CurveError(f"{path} is not a readable parquet file ({e})") from None
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    df = table.to_pandas()
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise CurveError(f"{path}: missing column(s) {missing}; a progress table needs {list(REQUIRED)}")
    scale = None
    if "points" in df.columns:
        if SCALE_KEY in meta:
            scale = points_scale(path, meta[SCALE_KEY])
        else:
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
