"""Write cached episodes as a LeRobotDataset v3 (through LeRobot's own classes) plus the sidecar table.

The sidecar ``<root>/ars_episodes.parquet`` has one row per episode: ``episode_index, source,
outcome, instruction, target_object, other_object, seed, faults``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from ars.common import atomic
from sim_eval.maniskill.episode_record import EpisodeRecord
from sim_eval.maniskill.features import IMAGE_KEY, lerobot_features

SIDECAR_NAME = "ars_episodes.parquet"
SIDECAR_COLUMNS = (
    "episode_index",
    "source",
    "outcome",
    "instruction",
    "target_object",
    "other_object",
    "seed",
    "faults",
)


def write_sidecar(rows: list[dict], path: Path) -> None:
    """Write the per-episode table atomically (tmp file + ``os.replace``)."""
    frame = pd.DataFrame(rows, columns=list(SIDECAR_COLUMNS))
    frame = frame.astype({"episode_index": "int64", "seed": "int64"})
    atomic.write_parquet(path, frame)


def read_sidecar(root: Path) -> pd.DataFrame:
    return pd.read_parquet(Path(root) / SIDECAR_NAME)


def write_dataset(
    records: Iterable[EpisodeRecord],
    root: Path,
    repo_id: str,
    fps: int,
    image_size: int | None,
    total: int | None = None,
    progress: bool = True,
    extra_features: dict[str, dict] | None = None,
) -> Path:
    """(Re)write the dataset at ``root`` from ``records`` (a partial dataset there is deleted first);
    ``extra_features`` are LeRobot feature specs recorded beside the demo data's. ``image_size`` None:
    episodes simulated without rendering, written without the camera video."""
    from sim_eval.datagen.dataset_writer import create_dataset

    root = Path(root)
    features = {**lerobot_features(image_size or 32), **(extra_features or {})}
    if image_size is None:
        del features[IMAGE_KEY]
    ds = create_dataset(root, repo_id, fps, features)
    rows: list[dict] = []
    keys = [k for k in features if k != IMAGE_KEY]
    from ars.common.progress import progress_bar

    bar = progress_bar(
        records,
        total=total,
        desc=f"writing {root.name}",
        unit="ep",
        disable=not progress,
    )
    for episode_index, record in enumerate(bar):
        arrays, task = record.arrays, record.meta.instruction
        for k in range(record.num_frames):
            frame = {key: arrays[key][k] for key in keys}
            if image_size is not None:
                frame[IMAGE_KEY] = arrays[IMAGE_KEY][k]
            frame["task"] = task
            ds.add_frame(frame)
        ds.save_episode()
        rows.append({"episode_index": episode_index, **asdict(record.meta)})
    ds.finalize()
    write_sidecar(rows, root / SIDECAR_NAME)
    return root
