"""One episode as the scorers see it: frames on demand, instruction, optional outcome, source.

Pure interface: decoding is done by a loader the dataset adapter (:mod:`ars.data.lerobot_io`) provides, so the
ARS core never imports torch or lerobot. Frames are original indices 0..T (T = n_frames - 1).
"""

from __future__ import annotations

from ars.common.errors import ArsError

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


class TrajectoryError(ArsError, ValueError):
    """An episode that cannot be used as given; the message names the dataset and episode."""


FrameLoader = Callable[[np.ndarray], np.ndarray]
FeatureLoader = Callable[[str], np.ndarray]


@dataclass(frozen=True)
class EpisodeKey:
    """Where an episode lives. ``index`` is global over the configured datasets (LeRobot's multi-dataset
    convention: datasets concatenated in config order); ``local_index`` is the dataset's own."""

    dataset: str
    local_index: int
    index: int

    def __str__(self) -> str:
        return f"{self.dataset} episode {self.local_index}"


@dataclass(frozen=True)
class Trajectory:
    """An episode opened for scoring.

    Attributes:
        key: dataset and episode indices.
        n_frames: T + 1.
        fps: frames per second of the recording.
        size: (height, width) of the scorer camera's frames.
        camera: the dataset feature the scorers see.
        instruction: the task in natural language (non-empty).
        source: "demo" or "rollout".
        outcome: True (success), False (failure) or None when unknown.
    """

    key: EpisodeKey
    n_frames: int
    fps: float
    size: tuple[int, int]
    camera: str
    instruction: str
    source: str
    outcome: bool | None
    _frames: FrameLoader = field(repr=False, compare=False)
    _feature: FeatureLoader = field(repr=False, compare=False)
    fingerprint: str = ""  # changes when the episode's recorded data or metadata changes (cache key)

    def __post_init__(self) -> None:
        if not self.instruction or not self.instruction.strip():
            raise TrajectoryError(f"{self.key}: the instruction (task) is empty; every episode needs one")
        if self.n_frames < 1:
            raise TrajectoryError(f"{self.key}: has no frames")
        if not self.fps > 0:
            raise TrajectoryError(f"{self.key}: fps must be > 0, got {self.fps}")
        if self.source not in ("demo", "rollout"):
            raise TrajectoryError(f"{self.key}: source must be demo or rollout, got {self.source!r}")

    @property
    def last_frame(self) -> int:
        return self.n_frames - 1

    def frames(self, start: int = 0, end: int | None = None, step: int = 1) -> np.ndarray:
        """Decode frames ``start..end`` inclusive (original indices), every ``step``-th.

        Returns:
            uint8 array (N, H, W, 3).
        """
        end = self.last_frame if end is None else end
        if not (0 <= start <= end <= self.last_frame) or step < 1:
            raise TrajectoryError(
                f"{self.key}: frame range [{start}, {end}] step {step} is outside [0, {self.last_frame}]"
            )
        return self.frames_at(np.arange(start, end + 1, step))

    def frames_at(self, indices: np.ndarray) -> np.ndarray:
        """Decode the given original frame indices; uint8 (N, H, W, 3)."""
        idx = np.asarray(indices, dtype=np.int64)
        if idx.size and (idx.min() < 0 or idx.max() > self.last_frame):
            raise TrajectoryError(f"{self.key}: frame indices must lie in [0, {self.last_frame}]")
        return self._frames(idx)

    def feature(self, name: str) -> np.ndarray:
        """A per-frame non-video feature (e.g. ``privileged.object_pos``) as float array (T+1, d)."""
        return self._feature(name)

    @classmethod
    def from_frames(
        cls,
        frames: np.ndarray,
        instruction: str,
        fps: float = 10.0,
        outcome: bool | None = None,
        source: str = "rollout",
        features: dict[str, np.ndarray] | None = None,
        index: int = 0,
    ) -> Trajectory:
        """An in-memory trajectory (tests, tools, notebooks).

        Args:
            frames: uint8 (T+1, H, W, 3).
            features: optional per-frame arrays (T+1, d) served by ``feature``.
        """
        arr = np.asarray(frames)
        if arr.ndim != 4 or arr.shape[-1] != 3 or arr.dtype != np.uint8:
            raise TrajectoryError(f"frames must be a uint8 array (T+1, H, W, 3), got {arr.dtype} {arr.shape}")
        feats = dict(features or {})

        def feature(name: str) -> np.ndarray:
            if name not in feats:
                raise TrajectoryError(f"in-memory trajectory has no feature {name!r}; has {sorted(feats)}")
            return np.asarray(feats[name], dtype=np.float64).reshape(arr.shape[0], -1)

        return cls(
            key=EpisodeKey("memory", index, index),
            n_frames=int(arr.shape[0]),
            fps=float(fps),
            size=(int(arr.shape[1]), int(arr.shape[2])),
            camera="memory",
            instruction=instruction,
            source=source,
            outcome=outcome,
            _frames=lambda idx: arr[np.asarray(idx, dtype=np.int64)],
            _feature=feature,
        )
