"""Chunk samples for image-input policies (π0.5), read through LeRobot's dataset with delta timestamps.

For a kept chunk starting at t: the scorer camera's frame o_t as float (3, H, W) in [0, 1],
``observation.state`` at t, the instruction, and ``action`` (H, d_a) = a_{t:t+H-1} with LeRobot's
``action_is_pad`` past the episode end. Statistics are LeRobot's (with quantiles, which π0.5 normalises
with), aggregated over the configured datasets.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from policy.chunk_pools import ChunkRef


class ImageChunks:
    def __init__(self, specs: list[tuple[str, str, Path]], horizon: int, camera: str, state_key: str):
        """specs: (dataset name, repo_id, root) for each configured dataset."""
        from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        self.horizon, self.camera, self.state_key = horizon, camera, state_key
        self.datasets = {}
        for name, repo_id, root in specs:
            meta_fps = LeRobotDatasetMetadata(repo_id, root=root).fps
            self.datasets[name] = LeRobotDataset(
                repo_id,
                root=root,
                delta_timestamps={"action": [i / meta_fps for i in range(horizon)]},
                video_backend="pyav",
            )

    def sample(self, ref: ChunkRef) -> dict:
        ds = self.datasets[ref.dataset]
        ep = ds.meta.episodes[ref.dataset_episode_index]
        item = ds[int(ep["dataset_from_index"]) + ref.start]
        return {
            self.camera: np.asarray(item[self.camera], dtype=np.float32),
            "observation.state": np.asarray(item[self.state_key], dtype=np.float32),
            "action": np.asarray(item["action"], dtype=np.float32),
            "action_is_pad": np.asarray(item["action_is_pad"], dtype=bool),
            "task": item["task"],
        }

    def stats(self) -> dict:
        from lerobot.datasets.compute_stats import aggregate_stats

        keys = (self.camera, self.state_key, "action")
        agg = aggregate_stats([{k: ds.meta.stats[k] for k in keys} for ds in self.datasets.values()])
        if self.state_key != "observation.state":
            agg["observation.state"] = agg.pop(self.state_key)
        return agg

    def dims(self) -> dict[str, tuple[int, ...]]:
        ds = next(iter(self.datasets.values()))
        h, w, c = ds.meta.features[self.camera]["shape"]
        return {
            self.camera: (c, h, w),
            "observation.state": tuple(ds.meta.features[self.state_key]["shape"]),
            "action": tuple(ds.meta.features["action"]["shape"]),
        }
