"""Candidate curves for ``ars_audit`` read from a file: a progress table of another reward model.

The parquet (or CSV) has ``frame_index`` and ``progress`` (floats 0..1) and identifies episodes either by
``dataset`` + ``dataset_episode_index`` or by ``episode_index`` (global, in config order); native
frames only, interpolated between them by the harness. An episode missing from the table fails with a
message naming it, so an audit is never silently a plain run.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from ars.data.trajectory import Trajectory


class CandidateTable:
    def __init__(self, path: str | Path) -> None:
        import pandas as pd

        self.path = Path(path).expanduser()
        if not self.path.is_file():
            raise ValueError(f"candidate_file {self.path} not found")
        df = pd.read_csv(self.path) if self.path.suffix == ".csv" else pd.read_parquet(self.path)
        for col in ("frame_index", "progress"):
            if col not in df:
                raise ValueError(
                    f"candidate_file {self.path}: column {col!r} missing; has {list(df.columns)}"
                )
        self.by_local = {"dataset", "dataset_episode_index"} <= set(df.columns)
        if not self.by_local and "episode_index" not in df:
            raise ValueError(
                f"candidate_file {self.path}: needs episode_index, or dataset and dataset_episode_index"
            )
        keys = ["dataset", "dataset_episode_index"] if self.by_local else ["episode_index"]
        self.curves = {
            (k if isinstance(k, tuple) else (k,)): sorted(
                zip(g.frame_index.astype(int), g.progress.astype(float), strict=True)
            )
            for k, g in df.groupby(keys)
        }
        self.digest = hashlib.sha256(self.path.read_bytes()).hexdigest()[:16]  # the whole file, for logs

    def provenance(self) -> dict:
        """What every episode's score depends on: only the kind of candidate. The curve itself is part of
        each episode's cache entry (``episode_digest``), so editing one episode's candidate (a reviewer's
        correction, re-exported) rescores that episode only."""
        return {"table": "per-episode candidate curves"}

    def episode_digest(self, traj: Trajectory) -> str:
        """A short hash of this episode's candidate curve ("none" when the table has none)."""
        key = (traj.key.dataset, traj.key.local_index) if self.by_local else (traj.key.index,)
        curve = self.curves.get(key)
        if curve is None:
            return "none"
        raw = ";".join(f"{int(f)}:{float(p)!r}" for f, p in curve)
        return hashlib.sha256(raw.encode()).hexdigest()[:12]

    def curve(self, traj: Trajectory) -> list[tuple[int, float]]:
        key = (traj.key.dataset, traj.key.local_index) if self.by_local else (traj.key.index,)
        if key not in self.curves:
            raise RuntimeError(f"{traj.key}: no candidate curve in {self.path}")
        return self.curves[key]
