"""The training episodes in memory: camera frames decoded once per run, state, task and target progress.

Frames are decoded through :mod:`ars.data.lerobot_io` (one catalog per camera, since a trajectory decodes
its own camera), resized to the model's ``image_size`` and kept as uint8 (T+1, 3, S, S) per camera, so a
training step only indexes arrays. Memory is about ``episodes * frames * cameras * 3 * S * S`` bytes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from ars.common.progress import progress_bar
from ars.data.lerobot_io import EpisodeCatalog
from ars.data.trajectory import EpisodeKey
from ars.distill.training_errors import TeacherMismatch


@dataclass(frozen=True)
class TrainingEpisode:
    """One labelled episode.

    Attributes:
        index: global episode index.
        frames: camera key -> uint8 tensor (T+1, 3, S, S), original frame order.
        state: float32 tensor (T+1, D), raw (the model normalises it).
        task: the episode's instruction.
        target: float32 tensor (T+1,), teacher progress in [0, 1] at every frame.
        native: int64 array of the teacher's native frames (where the figures are measured).
    """

    index: int
    frames: dict[str, torch.Tensor]
    state: torch.Tensor
    task: str
    target: torch.Tensor
    native: np.ndarray

    @property
    def n_frames(self) -> int:
        return int(self.target.shape[0])


def resize_frames(frames: np.ndarray, size: int) -> torch.Tensor:
    """uint8 (N, H, W, 3) -> uint8 (N, 3, size, size), area-averaged when shrinking."""
    x = torch.from_numpy(np.ascontiguousarray(frames)).permute(0, 3, 1, 2)
    if tuple(x.shape[-2:]) == (size, size):
        return x.contiguous()
    y = F.interpolate(x.float(), size=(size, size), mode="bilinear", antialias=True, align_corners=False)
    return y.round().clamp(0, 255).to(torch.uint8)


def load_episodes(
    catalogs: Mapping[str, EpisodeCatalog],
    keys: Mapping[int, EpisodeKey],
    episodes: Sequence[int],
    targets: Mapping[int, np.ndarray],
    native: Mapping[int, np.ndarray],
    state_key: str,
    image_size: int,
) -> dict[int, TrainingEpisode]:
    """Decode ``episodes`` (global indices) once: ``catalogs`` maps each camera to a catalog opened on it."""
    out: dict[int, TrainingEpisode] = {}
    first = next(iter(catalogs.values()))
    for ep in progress_bar(list(episodes), desc="decode frames", unit="ep"):
        key = keys[ep]
        traj = first.open(key)
        target = np.asarray(targets[ep], dtype=np.float32)
        if traj.n_frames != target.shape[0]:
            raise TeacherMismatch(
                f"{key}: {traj.n_frames} frames but the teacher's curve has {target.shape[0]}"
            )
        frames = {cam: resize_frames(cat.open(key).frames(), image_size) for cam, cat in catalogs.items()}
        state = torch.as_tensor(traj.feature(state_key), dtype=torch.float32).reshape(traj.n_frames, -1)
        out[ep] = TrainingEpisode(
            ep, frames, state, traj.instruction, torch.from_numpy(target), np.asarray(native[ep])
        )
    for cat in catalogs.values():
        cat.close()
    return out


def state_stats(episodes: Sequence[TrainingEpisode]) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-dimension mean and std (D,) of the state over every frame of ``episodes``."""
    state = torch.cat([e.state for e in episodes]).double()
    return state.mean(0).float(), state.std(0, unbiased=False).float()
