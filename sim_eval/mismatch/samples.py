"""The benchmark's 2 x size samples as scorer trajectories: each pair's video under its correct and its
mismatch instruction (`sec:semantic-mismatch`).

A mismatch sample is the same video with the other object's instruction; its privileged view is that
object's: ``privileged.object_*``, ``privileged.is_grasped``/``is_placed`` and ``next.success`` read the
mismatch object's features, so simulator-state scorers score the task the instruction names. Sample keys
are distinct per instruction (``<name>/correct``, ``<name>/mismatch``) so score caches keep them apart.
"""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path

import pandas as pd

from ars.common.errors import ArsError
from ars.data.trajectory import EpisodeKey, Trajectory
from sim_eval.maniskill.features import IMAGE_KEY

INSTRUCTIONS = ("correct", "mismatch")
MISMATCH_VIEW = {
    "privileged.object_pos": "privileged.other_pos",
    "privileged.object_quat": "privileged.other_quat",
    "privileged.object_rest_z": "privileged.other_rest_z",
    "privileged.is_grasped": "privileged.is_other_grasped",
    "privileged.is_placed": "privileged.is_other_placed",
    "next.success": "next.other_success",
}


class BenchmarkError(ArsError, ValueError):
    pass


@dataclasses.dataclass(frozen=True)
class Sample:
    pair_id: int
    instruction: str  # correct | mismatch
    key: EpisodeKey


class Benchmark:
    """A generated benchmark folder (``python -m sim_eval.datagen.mismatch_data``)."""

    def __init__(self, root: Path, name: str = "mismatch"):
        from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec

        self.root = Path(root)
        if not (self.root / "pairs.parquet").is_file() or not (self.root / "dataset").is_dir():
            raise BenchmarkError(
                f"{self.root} is not a generated benchmark (no pairs.parquet and dataset/); make one with "
                f"`python -m sim_eval.datagen.mismatch_data out={self.root} size=500`"
            )
        self.name = name
        self.pairs = pd.read_parquet(self.root / "pairs.parquet").sort_values("pair_id")
        spec = DatasetSpec(name, "ars_learn/semantic_mismatch", self.root / "dataset", source="demo")
        self.episodes = LeRobotEpisodes(spec, IMAGE_KEY, OutcomeSpec())

    def samples(self, size: int | None = None) -> list[Sample]:
        """Both samples of the first ``size`` pairs (all when None), correct first."""
        rows = self.pairs if size is None else self.pairs.head(size)
        out = []
        for i, row in enumerate(rows.itertuples()):
            for j, which in enumerate(INSTRUCTIONS):
                key = EpisodeKey(f"{self.name}/{which}", int(row.pair_id), 2 * i + j)
                out.append(Sample(int(row.pair_id), which, key))
        return out

    def open(self, sample: Sample) -> Trajectory:
        row = self.pairs.set_index("pair_id").loc[sample.pair_id]
        base = self.episodes.open(int(row.episode_index))
        text = str(row[f"{sample.instruction}_instruction"])
        feature = base._feature
        if sample.instruction == "mismatch":

            def feature(name: str, _f=base._feature) -> object:
                return _f(MISMATCH_VIEW.get(name, name))

        fp = hashlib.sha256(f"{base.fingerprint}|{text}".encode()).hexdigest()[:16]
        return dataclasses.replace(
            base,
            key=sample.key,
            instruction=text,
            source="rollout",
            outcome=sample.instruction == "correct",
            _feature=feature,
            fingerprint=fp,
        )
