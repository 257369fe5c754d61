"""Write cached episodes as a LeRobotDataset v3 (through LeRobot's own classes) plus the sidecar table.

The sidecar ``<root>/ars_episodes.parquet`` has one row per episode: ``episode_index, source,
outcome, instruction, target_object, other_object, seed, faults``.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from ars import atomic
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
    image_size: int,
    total: int | None = None,
    progress: bool = True,
    extra_features: dict[str, dict] | None = None,
) -> Path:
    """(Re)write the dataset at ``root`` from ``records`` (a partial dataset there is deleted first);
    ``extra_features`` are LeRobot feature specs recorded beside the demo data's."""
    import av.logging
    import datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from tqdm.auto import tqdm

    os.environ.setdefault("SVT_LOG", "1")  # libsvtav1 prints its whole config per video otherwise
    datasets.disable_progress_bars()  # one "Map" bar per episode otherwise; ours below covers it
    av.logging.set_level(av.logging.ERROR)  # and one FFmpeg "second pass" line per video
    root = Path(root)
    if root.exists():
        shutil.rmtree(root)
    root.parent.mkdir(parents=True, exist_ok=True)
    # Streaming encoding feeds frames straight to the encoder instead of writing PNGs first: same
    # videos, about half the write time.
    features = {**lerobot_features(image_size), **(extra_features or {})}
    ds = LeRobotDataset.create(
        repo_id,
        fps=fps,
        features=features,
        root=root,
        use_videos=True,
        streaming_encoding=True,
        video_backend="pyav",  # no system FFmpeg for torchcodec; avoids its import traceback
    )
    rows: list[dict] = []
    keys = [k for k in features if k != IMAGE_KEY]
    bar = tqdm(records, total=total, desc=f"writing {root.name}", unit="ep", disable=not progress)
    for episode_index, record in enumerate(bar):
        arrays, task = record.arrays, record.meta.instruction
        for k in range(record.num_frames):
            frame = {key: arrays[key][k] for key in keys}
            frame[IMAGE_KEY] = arrays[IMAGE_KEY][k]
            frame["task"] = task
            ds.add_frame(frame)
        ds.save_episode()
        rows.append({"episode_index": episode_index, **asdict(record.meta)})
    ds.finalize()
    write_sidecar(rows, root / SIDECAR_NAME)
    return root
