"""Checking and shaping the progress model's inputs: camera frames, state, task strings, causal stacks.

Frames are channel-first, uint8 (0..255) or float (0..1); a time axis holds original frame indices in order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch
from torch import Tensor

from ars.distill.errors import MissingCamera, ProgressInputError

FrameInput = Tensor | np.ndarray | Mapping[str, Tensor | np.ndarray]


def camera_frames(frames: FrameInput, camera_keys: Sequence[str]) -> dict[str, Tensor]:
    """The frames of every camera the model reads, by key.

    ``frames`` is a mapping camera key -> array, or a bare array when the model reads one camera.
    """
    if not isinstance(frames, Mapping):
        if len(camera_keys) != 1:
            raise ProgressInputError(
                f"the model reads {len(camera_keys)} cameras ({', '.join(camera_keys)}): pass a mapping "
                f"camera key -> frames, not one array"
            )
        return {camera_keys[0]: torch.as_tensor(frames)}
    return {key: torch.as_tensor(required(frames, key, "frames")) for key in camera_keys}


def required(data: Mapping[str, Any], key: str, what: str) -> Any:
    """``data[key]``, or :class:`MissingCamera` listing the keys ``data`` has."""
    if key not in data:
        have = ", ".join(sorted(map(str, data))) or "none"
        raise MissingCamera(
            f"the progress model reads {key!r} but the {what} given has no such key; it has: {have} "
            f"(set camera_keys / state_key to keys of the dataset)"
        )
    return data[key]


def as_unit_frames(frames: Tensor, key: str) -> Tensor:
    """(..., 3, H, W) uint8 or float -> float32 in [0, 1], same shape."""
    if frames.ndim < 3 or frames.shape[-3] != 3:
        raise ProgressInputError(
            f"{key}: frames must be channel-first RGB (..., 3, H, W), got shape {tuple(frames.shape)}"
        )
    if frames.dtype == torch.uint8:
        return frames.float() / 255.0
    if not frames.is_floating_point():
        raise ProgressInputError(f"{key}: frames must be uint8 or float, got {frames.dtype}")
    if frames.numel() and (frames.min() < 0.0 or frames.max() > 1.0):
        raise ProgressInputError(f"{key}: float frames must lie in [0, 1] (pass uint8 for 0..255 pixels)")
    return frames.float()


def as_state(state: Tensor | np.ndarray, dim: int, key: str) -> Tensor:
    """(..., D) -> float32, checking D against the model's ``state_dim``."""
    state = torch.as_tensor(state)
    if state.ndim < 1 or state.shape[-1] != dim:
        raise ProgressInputError(f"{key}: expected (..., {dim}) numbers, got shape {tuple(state.shape)}")
    return state.float()


def task_list(task: str | Sequence[str], batch_size: int) -> list[str]:
    """One task string per batch item (a single string applies to all)."""
    if isinstance(task, str):
        return [task] * batch_size
    tasks = [str(t) for t in task]
    if len(tasks) == 1:
        return tasks * batch_size
    if len(tasks) != batch_size:
        raise ProgressInputError(f"expected 1 or {batch_size} task strings, got {len(tasks)}")
    return tasks


def causal_index(n_frames: int, k: int) -> Tensor:
    """(T, k) int64: row t lists frames t-k+1..t, clamped at 0 (frame 0 repeated before the start)."""
    t = torch.arange(n_frames).unsqueeze(1)
    return (t + torch.arange(1 - k, 1).unsqueeze(0)).clamp_min(0)


def last_k(x: Tensor, k: int, item_dims: int) -> Tensor:
    """A batch with an optional time axis -> (B, k, ...): the last k steps, the first repeated when fewer.

    ``item_dims`` is the number of dims of one step (3 for a frame, 1 for a state).
    """
    if x.ndim == item_dims + 1:
        x = x.unsqueeze(1)
    if x.ndim != item_dims + 2:
        raise ProgressInputError(
            f"expected a batch (B, [n,] ...) of {item_dims}-d steps, got {tuple(x.shape)}"
        )
    x = x[:, -k:]
    if x.shape[1] < k:
        x = torch.cat([x[:, :1].expand(-1, k - x.shape[1], *x.shape[2:]), x], dim=1)
    return x
