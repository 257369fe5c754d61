"""Curves of other reward models (Robometer, LRM, R²VLM, SOLE-R1, ...) imported from a file, normalised
with the model's output convention (`app:output-normalization`, :mod:`ars.metrics.normalization`).

File (parquet, or CSV by suffix): ``frame_index`` and one value column, with episodes named either by
``dataset`` + ``dataset_episode_index`` or by the global ``episode_index`` (config order), as for
``ars_audit``'s candidate files. The value column is ``raw`` (the model's own output, converted by the
convention) or, when there is no ``raw``, ``progress`` (already in [0, 1], used as given); ``column``
names another raw column. Rows are the model's native prediction frames, kept as the score's frames
(Robometer's 8 sampled frames stay 8): curation interpolates between them, metrics use them as they are.
Each episode needs frame 0 and its last frame. An episode missing from the file, or with bad rows, gets
a failed score that says why. Conventions with integer outputs (R²VLM, SOLE-R1 affine, ARS) also give
``points`` and their scale, but only when every value in the file is a whole number, so that one run
never mixes integer and float episodes.

SOLE-R1's main convention maps to [-1, 1], which cannot cross the scorer boundary (progress is in
[0, 1]); ``sole_r1`` therefore defaults to the affine convention (raw + 100) / 200. It is monotone, so
the zero-threshold rule keeps the same chunks; compute metrics in the signed convention from the raw
file with ``python -m ars.metrics``.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory
from ars.metrics.normalization import normalize
from ars.metrics.series import MetricsInputError

# model -> its default output convention (a name in ars.metrics.normalization.CONVENTIONS)
MODELS = {
    "robometer": "robometer",
    "lrm": "lrm",
    "r2vlm": "r2vlm",
    "sole_r1": "sole_r1_affine",
    "topreward": "topreward_linear",  # log-probs written by another TOPReward implementation
}
# conventions whose progress lies in [0, 1] (sole_r1's signed one does not)
CONVENTIONS = ("lrm", "robometer", "r2vlm", "sole_r1_affine", "topreward_linear", "topreward_prob", "ars")
PROGRESS = "progress"


class ExternalScorer:
    name = "external"
    version = "1"

    def __init__(
        self,
        file: str | None = None,
        model: str | None = None,
        convention: str | None = None,
        column: str | None = None,
    ) -> None:
        if not file:
            raise ValueError(
                "external needs the predictions file: set curation.scorer.params.file=PATH (parquet or "
                "CSV: episode_index or dataset + dataset_episode_index, frame_index, raw or progress)"
            )
        if model is not None and model not in MODELS:
            raise ValueError(f"model={model!r} is unknown; known models: {', '.join(sorted(MODELS))}")
        if convention == "sole_r1":
            raise ValueError(
                "convention=sole_r1 maps to [-1, 1] but scores must lie in [0, 1]: use "
                "convention=sole_r1_affine (the same zero-threshold selection); compute metrics in the "
                "signed convention from the raw file with python -m ars.metrics"
            )
        if convention is not None and convention not in CONVENTIONS:
            raise ValueError(f"convention={convention!r} is unknown; use one of: {', '.join(CONVENTIONS)}")
        self.path = Path(file).expanduser()
        if not self.path.is_file():
            raise ValueError(f"curation.scorer.params.file={str(self.path)!r} not found")
        self.table, self.by_local, self.column = _load(self.path, column)
        values = [v for _, v in self.table.values()]
        self.whole = bool(values) and all(np.all(np.mod(v, 1) == 0) for v in values)
        if self.column == PROGRESS and convention is not None:
            raise ValueError(
                f"{self.path.name}: the 'progress' column is used as given, so convention={convention!r} "
                "would not apply: put raw outputs in a column 'raw' (or name it with .column)"
            )
        if self.column != PROGRESS and convention is None and model is None:
            raise ValueError(
                f"{self.path.name}: raw values (column {self.column!r}) need their output convention: set "
                f"curation.scorer.params.model (one of {', '.join(sorted(MODELS))}) or .convention"
            )
        self.model = model
        self.convention = None if self.column == PROGRESS else convention or MODELS[str(model)]
        self.digest = hashlib.sha256(self.path.read_bytes()).hexdigest()[:16]

    def provenance(self) -> dict[str, Any]:
        return {
            "scorer": self.name,
            "version": self.version,
            "file": str(self.path),
            "sha256": self.digest,
            "model": self.model,
            "column": self.column,
            "convention": self.convention,
        }

    def score(self, trajectory: Trajectory) -> EpisodeScore:
        k = trajectory.key
        key = (k.dataset, k.local_index) if self.by_local else (k.index,)
        rows = self.table.get(key)
        if rows is None:
            return self._failed(trajectory, f"no predictions for {k} in {self.path.name}")
        frames, values = rows
        try:
            last, prov = trajectory.last_frame, self.provenance()
            return episode_score(k.index, frames, values, last, self.convention, prov, self.whole)
        except ValueError as e:
            return self._failed(trajectory, f"{k} in {self.path.name}: {e}")

    def _failed(self, trajectory: Trajectory, why: str) -> EpisodeScore:
        return EpisodeScore.failed(trajectory.key.index, why, self.provenance())


def episode_score(
    index: int,
    frames: np.ndarray,
    values: np.ndarray,
    last_frame: int,
    convention: str | None,
    provenance: dict[str, Any],
    keep_points: bool = True,
) -> EpisodeScore:
    """One episode's score from its rows (pure). ``frames`` int (N,), ``values`` float (N,) raw outputs
    (or progress when ``convention`` is None); ``keep_points``: return the convention's integer points
    when it has them. Raises ValueError naming the problem."""
    order = np.argsort(frames, kind="stable")
    f, v = np.asarray(frames, dtype=np.int64)[order], np.asarray(values, dtype=np.float64)[order]
    if np.any(np.diff(f) == 0):
        raise ValueError(f"frame {int(f[np.flatnonzero(np.diff(f) == 0)[0]])} appears twice")
    if f[0] != 0 or f[-1] != last_frame:
        raise ValueError(
            f"native predictions must include frame 0 and the last frame {last_frame}; "
            f"the file has frames {f[0]}..{f[-1]}"
        )
    if not np.all(np.isfinite(v)) and convention not in ("topreward_linear", "topreward_prob"):
        raise ValueError("values must be finite numbers")
    if convention is None:
        if v.min() < 0.0 or v.max() > 1.0:
            raise ValueError(
                f"progress must lie in [0, 1], got [{v.min():.4g}, {v.max():.4g}]; raw model outputs go in "
                "a column 'raw' with curation.scorer.params.model set"
            )
        return EpisodeScore(index, [int(x) for x in f], [float(x) for x in v], provenance=provenance)
    try:
        out = normalize(convention, v)
    except MetricsInputError as e:
        raise ValueError(str(e)) from None
    points = [int(x) for x in out.points] if out.points is not None and keep_points else None
    return EpisodeScore(
        index,
        [int(x) for x in f],
        [float(x) for x in out.progress],
        points,
        out.scale if points is not None else None,
        provenance=provenance,
        extra={"raw": [float(x) for x in v], "clipped": out.clipped},
    )


def _load(path: Path, column: str | None) -> tuple[dict[tuple, tuple[np.ndarray, np.ndarray]], bool, str]:
    """({episode key: (frames, values)}, keyed by dataset + local index?, value column)."""
    import pandas as pd

    try:
        df = pd.read_csv(path) if path.suffix.lower() == ".csv" else pd.read_parquet(path)
    except Exception as e:  # noqa: BLE001 - pandas/pyarrow raise many types for unreadable files
        kind = "CSV" if path.suffix.lower() == ".csv" else "parquet"
        raise ValueError(f"{path}: not a readable {kind} file ({e})") from None
    col = column or ("raw" if "raw" in df.columns else PROGRESS)
    for c in ("frame_index", col):
        if c not in df.columns:
            raise ValueError(f"{path}: column {c!r} missing; has {list(df.columns)}")
    by_local = {"dataset", "dataset_episode_index"} <= set(df.columns)
    if not by_local and "episode_index" not in df.columns:
        raise ValueError(f"{path}: needs episode_index, or dataset and dataset_episode_index columns")
    for c in ("frame_index", col):
        if not pd.api.types.is_numeric_dtype(df[c]) or pd.api.types.is_bool_dtype(df[c]):
            raise ValueError(f"{path}: column {c!r} must be numeric, got {df[c].dtype}")
    if not np.all(np.mod(df["frame_index"].to_numpy(np.float64), 1) == 0):
        raise ValueError(f"{path}: frame_index must hold whole numbers (original frame indices)")
    keys = ["dataset", "dataset_episode_index"] if by_local else ["episode_index"]
    table = {}
    for k, g in df.groupby(keys, sort=False):
        k = k if isinstance(k, tuple) else (k,)
        key = (str(k[0]), int(k[1])) if by_local else (int(k[0]),)
        table[key] = (g["frame_index"].to_numpy(np.int64), g[col].to_numpy(np.float64))
    return table, by_local, col
