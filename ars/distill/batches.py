"""Training batches of the progress model, drawn as a pure function of (seed, step).

An item is one frame t of a train episode, drawn uniformly over all train frames: its causal stack of
frames t-k+1..t per camera (frame 0 repeated before the start), the same stack of states, the episode's
task and the teacher's progress at t. Bootstrap weights (Poisson(1) per item and head) let each head of
the ensemble see its own resample, so the heads disagree where the data do not pin them down.

Because a batch depends only on (seed, step), a resumed run draws exactly the batches the uninterrupted
run would have drawn, with no sampler state to save.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from ars.distill.episodes import TrainingEpisode

_BATCH_STREAM = 2803


def draw_items(
    lengths: Sequence[int], step: int, seed: int, batch_size: int
) -> tuple[np.ndarray, np.ndarray]:
    """(episode positions (B,), frames (B,)): B frames drawn uniformly over episodes of ``lengths`` frames."""
    rng = np.random.default_rng([int(seed), _BATCH_STREAM, int(step)])
    starts = np.concatenate([[0], np.cumsum(lengths)])
    flat = rng.integers(0, int(starts[-1]), size=batch_size)
    pos = np.searchsorted(starts, flat, side="right") - 1
    return pos, flat - starts[pos]


def head_weights(step: int, seed: int, batch_size: int, heads: int) -> np.ndarray:
    """Bootstrap weights (B, heads), Poisson(1) counts drawn from (seed, step)."""
    rng = np.random.default_rng([int(seed), _BATCH_STREAM + 1, int(step)])
    return rng.poisson(1.0, size=(batch_size, heads)).astype(np.float32)


def shift_stacks(frames: torch.Tensor, step: int, seed: int, pad: int) -> torch.Tensor:
    """Random-shift augmentation: each item's stack (B, k, 3, S, S) uint8 is padded by ``pad`` pixels
    (edge replicated) and cropped back to S x S at an offset in [0, 2 pad] drawn from (seed, step), the
    same offset for every frame of the item's stack (time stays consistent). ``pad=0`` returns ``frames``."""
    if pad <= 0:
        return frames
    b, k, c, h, w = frames.shape
    rng = np.random.default_rng([int(seed), _BATCH_STREAM + 2, int(step)])
    dy, dx = rng.integers(0, 2 * pad + 1, size=(2, b))
    padded = torch.nn.functional.pad(frames.reshape(b, k * c, h, w).float(), (pad,) * 4, mode="replicate")
    out = torch.stack([padded[i, :, dy[i] : dy[i] + h, dx[i] : dx[i] + w] for i in range(b)])
    return out.to(frames.dtype).reshape(b, k, c, h, w)


def make_batch(
    episodes: Sequence[TrainingEpisode],
    step: int,
    seed: int,
    batch_size: int,
    frame_stack: int,
    state_key: str,
    task_key: str,
    target_key: str,
    mask_key: str | None = None,
    heads: int = 1,
    shift: int = 0,
) -> dict[str, Any]:
    """The batch of ``step``: cameras (B, k, 3, S, S) uint8 (randomly shifted by up to ``shift`` pixels,
    :func:`shift_stacks`), state (B, k, D), task (B strings), target (B,) in [0, 1], and (with
    ``mask_key``) bootstrap weights (B, heads)."""
    pos, frames = draw_items([e.n_frames for e in episodes], step, seed, batch_size)
    offsets = np.arange(1 - frame_stack, 1)
    stacks = [np.clip(t + offsets, 0, None) for t in frames]
    items = [(episodes[p], torch.from_numpy(s)) for p, s in zip(pos, stacks, strict=True)]
    batch: dict[str, Any] = {
        cam: shift_stacks(torch.stack([e.frames[cam][s] for e, s in items]), step, seed, shift)
        for cam in episodes[0].frames
    }
    batch[state_key] = torch.stack([e.state[s] for e, s in items])
    batch[task_key] = [e.task for e, _ in items]
    batch[target_key] = torch.stack([episodes[p].target[int(t)] for p, t in zip(pos, frames, strict=True)])
    if mask_key is not None:
        batch[mask_key] = torch.from_numpy(head_weights(step, seed, batch_size, heads))
    return batch
