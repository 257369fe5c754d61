"""Decoded frames of one trajectory kept between the tool calls of a session, bounded in bytes.

Agents look at overlapping intervals again and again (a proposal tile, then a verification tile around
each event boundary); the cache lets a later call decode only the frames no earlier call decoded. It is
a least-recently-used map from original frame index to pixels, holding at most ``max_bytes`` of them;
it lives and dies with its session, so a batch of many sessions holds at most one cap per live session.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence

import numpy as np

DEFAULT_MAX_BYTES = 256 * 2**20  # 256 MiB: ~1,300 frames of 256x256, ~270 of 640x480

FrameLoader = Callable[[np.ndarray], np.ndarray]


class FrameCache:
    """An LRU of decoded frames in front of a loader.

    Args:
        load: decodes original frame indices, int64 (M,) ascending and unique, to uint8 (M, H, W, 3)
            (e.g. ``Trajectory.frames_at``).
        max_bytes: the most pixel bytes kept; 0 keeps nothing (every call decodes).
    """

    def __init__(self, load: FrameLoader, max_bytes: int = DEFAULT_MAX_BYTES) -> None:
        if max_bytes < 0:
            raise ValueError(f"frame cache max_bytes must be >= 0, got {max_bytes}")
        self._load = load
        self.max_bytes = max_bytes
        self._frames: OrderedDict[int, np.ndarray] = OrderedDict()
        self.nbytes = 0  # pixel bytes held now
        self.hits = 0  # frames served from the cache
        self.misses = 0  # frames decoded

    def __len__(self) -> int:
        return len(self._frames)

    def __contains__(self, index: int) -> bool:
        return index in self._frames

    def frames_at(self, indices: Sequence[int] | np.ndarray) -> np.ndarray:
        """The frames at ``indices`` (original indices, any order, repeats allowed), decoding only the ones
        not held. Returns a new uint8 array (N, H, W, 3) the caller may modify."""
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        if not idx.size:
            return self._load(idx)
        got: dict[int, np.ndarray] = {}
        missing = []
        for i in np.unique(idx).tolist():
            frame = self._frames.get(i)
            if frame is None:
                missing.append(i)
            else:
                self._frames.move_to_end(i)
                got[i] = frame
        self.hits += len(got)
        if missing:
            decoded = self._load(np.asarray(missing, dtype=np.int64))
            self.misses += len(missing)
            for i, frame in zip(missing, decoded, strict=True):
                got[i] = frame
                self._put(i, frame)
        return np.stack([got[i] for i in idx.tolist()])

    def clear(self) -> None:
        self._frames.clear()
        self.nbytes = 0

    def _put(self, index: int, frame: np.ndarray) -> None:
        if frame.nbytes > self.max_bytes:
            return
        # An own contiguous copy: a view would pin the whole decoded batch, and the bytes count would lie.
        kept = np.array(frame, copy=True)
        kept.flags.writeable = False
        self._frames[index] = kept
        self.nbytes += kept.nbytes
        while self.nbytes > self.max_bytes:
            _, old = self._frames.popitem(last=False)
            self.nbytes -= old.nbytes
