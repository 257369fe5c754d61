"""One simulated episode as arrays, and its atomic npz cache file (no simulator).

Arrays are keyed by the feature names of ``features.py``; every array has T + 1 rows (frames
0..T). Frames are uint8 (T + 1, H, W, 3).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ars.common import atomic
from sim_eval.maniskill.features import IMAGE_KEY, NUMERIC_KEYS, SUCCESS_KEY

_META_KEY = "__meta__"


@dataclass(frozen=True)
class EpisodeMeta:
    """Sidecar facts of one episode (one row of ``ars_episodes.parquet``, less ``episode_index``)."""

    source: str  # "demo" | "rollout"
    seed: int
    instruction: str
    target_object: str
    other_object: str
    faults: str  # comma-joined fault names, "" for demos
    outcome: str  # "success" | "failure": the simulator's check at the last frame


@dataclass
class EpisodeRecord:
    arrays: dict[str, np.ndarray]
    meta: EpisodeMeta

    def __post_init__(self) -> None:
        missing = [k for k in (IMAGE_KEY, *NUMERIC_KEYS) if k not in self.arrays]
        if missing:
            raise ValueError(f"episode record lacks arrays {missing}")
        lengths = {k: len(v) for k, v in self.arrays.items()}
        if len(set(lengths.values())) != 1:
            raise ValueError(f"episode arrays differ in length: {lengths}")

    @property
    def num_frames(self) -> int:
        return len(self.arrays[IMAGE_KEY])

    @property
    def final_success(self) -> bool:
        return bool(self.arrays[SUCCESS_KEY][-1, 0])


def save_record(record: EpisodeRecord, path: Path) -> None:
    """Write ``record`` as a compressed npz, atomically (a reader never sees half a file)."""
    payload = {k: np.asarray(v) for k, v in record.arrays.items()}
    payload[_META_KEY] = np.asarray(json.dumps(asdict(record.meta)))

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:  # a file object: np.savez would append .npz to a path
            np.savez_compressed(f, **payload)

    atomic.write_bytes_with(path, write)


def load_record(path: Path) -> EpisodeRecord:
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != _META_KEY}
        meta = EpisodeMeta(**json.loads(str(data[_META_KEY])))
    return EpisodeRecord(arrays=arrays, meta=meta)
