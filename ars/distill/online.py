"""The progress model in a control loop: ``reset(task)`` at an episode's start, ``step(frames, state)`` at
every frame, giving that frame's progress in [0, 1] and uncertainty.

It keeps the features of the last k frames (encoding each frame once, as it arrives), so a step costs one
frame through the CNN plus the heads; the numbers equal those of
:meth:`~ars.distill.modeling_progress.ProgressRewardModel.progress_and_uncertainty` on the whole episode
up to float rounding (the same arithmetic on a batch of 1 instead of T frames).
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

import ars.distill.inputs as inputs
from ars.distill.errors import NotReset
from ars.distill.modeling_progress import ProgressRewardModel


class ProgressModel:
    """Online progress of one episode at a time.

    Attributes:
        frame_index: the original index of the last frame stepped (-1 right after ``reset``).
        step_seconds: wall time of the last ``step`` (its latency), in seconds.
    """

    def __init__(self, model: ProgressRewardModel) -> None:
        self.model = model.eval()
        self._k = model.config.frame_stack
        self._task: Tensor | None = None
        self._features: deque[Tensor] = deque(maxlen=self._k)
        self.frame_index = -1
        self.step_seconds = 0.0

    @classmethod
    def load(cls, folder: str | Path) -> ProgressModel:
        """A model saved with ``save_pretrained`` (on the device its config names)."""
        return cls(ProgressRewardModel.from_pretrained(folder))

    def reset(self, task: str) -> None:
        """Start an episode of ``task`` (a task string the model was trained on)."""
        self._task = self.model.task_index([task])
        self._features.clear()
        self.frame_index = -1

    @torch.no_grad()
    def step(self, frames: inputs.FrameInput, state: Tensor | np.ndarray) -> tuple[float, float]:
        """The next frame: ``frames`` (3, H, W) uint8 or float per camera (a mapping camera key -> frame, or
        one array for a one-camera model), ``state`` (D,) -> (progress in [0, 1], uncertainty >= 0)."""
        start = time.perf_counter()
        if self._task is None:
            raise NotReset("call reset(task) before the first step of an episode")
        cams = inputs.camera_frames(frames, self.model.config.camera_keys)
        images = {key: inputs.as_unit_frames(v, key).unsqueeze(0) for key, v in cams.items()}
        state = inputs.as_state(state, self.model.config.state_dim, self.model.config.state_key).reshape(
            1, -1
        )
        feature = self.model.frame_features(images, state)  # (1, feature_dim)
        if not self._features:
            self._features.extend([feature] * (self._k - 1))  # frame 0 stands in for frames before it
        self._features.append(feature)
        stack = torch.stack(list(self._features), dim=1)  # (1, k, feature_dim), oldest first
        progress, spread = self.model.progress_uncertainty(self.model.head_probabilities(stack, self._task))
        self.frame_index += 1
        self.step_seconds = time.perf_counter() - start
        return float(progress[0]), float(spread[0])
