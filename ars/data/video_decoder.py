"""Decode chosen frames of one video file with PyAV, decoding as little as possible.

For each wanted timestamp the decoder either keeps decoding forward from where it is, or seeks to the
keyframe at or before the timestamp. It remembers the keyframes it has decoded (PyAV shows no index) and
seeks unless walking forward is cheaper than the worst a seek could cost (landing on the last keyframe
it knows). So a video with a keyframe every 2 frames (LeRobot's default) decodes about 1.5 frames per
wanted frame, and a long-GOP video costs at most about twice the frames a perfect plan would decode.

Timestamps are seconds in the file: a LeRobot v3 file holds several episodes one after another, each from
its own ``from_timestamp``. A decoded frame matches a timestamp when it lies within half a frame of it.
"""

from __future__ import annotations

from ars.common.errors import ArsError

import bisect
import math
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np


class MissingFrameError(ArsError, RuntimeError):
    """No frame of the video lies within half a frame of a requested timestamp."""


class VideoDecoder:
    """One open video file (the first video stream).

    Args:
        path: the video file.
        fps: its frame rate (frames per second).
        threads: decoder threads. 1 is fastest for seek-heavy access of small frames (frame threading
            delays the first frame after every seek); 0 lets the codec choose.
        seek_cost_frames: a seek is taken only when it skips more than this many frames.
    """

    def __init__(self, path: Path | str, fps: float, threads: int = 1, seek_cost_frames: int = 2) -> None:
        import av

        self.path = Path(path)
        self._container = av.open(str(path))
        self._stream = self._container.streams.video[0]
        self._stream.codec_context.thread_count = threads
        self._tb = float(self._stream.time_base)
        self._frame_ticks = 1.0 / (fps * self._tb)  # one frame in stream time-base ticks
        self._tol_s = 0.5 / fps
        self._seek_cost = seek_cost_frames
        self._keys: list[int] = []  # pts of the keyframes decoded so far, ascending
        self._frames: Iterator | None = None  # the decode generator since the last seek
        self._pos: int | None = None  # pts of the last decoded frame
        self._last_key: int | None = None  # pts of the last keyframe decoded in the current run
        self.decoded = 0  # frames decoded so far (for tests and benchmarks)
        self.seeks = 0

    def close(self) -> None:
        self._frames = None
        self._container.close()

    def frames_at_times(self, stamps: Sequence[float]) -> np.ndarray:
        """The frames at ``stamps`` (seconds in the file, strictly increasing).

        Returns:
            uint8 array (N, H, W, 3), RGB, one frame per stamp in order.

        Raises:
            MissingFrameError: no frame lies within half a frame of a stamp.
        """
        if any(b <= a for a, b in zip(stamps, stamps[1:], strict=False)):
            raise ValueError("stamps must be strictly increasing")
        out = []
        self._pos = None  # every call starts with a seek: the decoder state of an earlier call is not trusted
        for s in stamps:
            target = s / self._tb
            if self._should_seek(target):
                self._seek(target)
            out.append(self._decode_until(s))
        if not out:
            return np.zeros((0, self._stream.height, self._stream.width, 3), np.uint8)
        return np.stack(out)

    def _should_seek(self, target: float) -> bool:
        pos, key = self._pos, self._last_key
        if pos is None or key is None or target <= pos:
            return True
        skipped = (target - pos) / self._frame_ticks - 1  # frames decoded only to be thrown away
        if skipped <= self._seek_cost:
            return False
        # A seek lands on the last keyframe <= target: the last one known (`key` at least) or a later one
        # never decoded. Walking decodes target - pos frames; a seek at worst target - known, i.e.
        # pos - known more. Seek when the walk is longer than that: a bad landing at most doubles the
        # work, a good one skips whole GOPs.
        known = self._keys[bisect.bisect_right(self._keys, target) - 1]
        return target - pos > pos - known + self._seek_cost * self._frame_ticks

    def _seek(self, target: float) -> None:
        # A quarter frame past the target: lands on the target itself when it is a keyframe, never after it.
        self._container.seek(
            max(0, math.floor(target + 0.25 * self._frame_ticks)),
            backward=True,
            any_frame=False,
            stream=self._stream,
        )
        self.seeks += 1
        self._frames = self._container.decode(self._stream)
        self._pos = self._last_key = None

    def _decode_until(self, s: float) -> np.ndarray:
        assert self._frames is not None
        for frame in self._frames:
            if frame.pts is None:
                continue
            self.decoded += 1
            self._note(frame.pts, frame.key_frame)
            ts = frame.pts * self._tb
            if abs(ts - s) < self._tol_s:
                return frame.to_ndarray(format="rgb24")
            if ts > s:
                break
        self._pos = None
        raise MissingFrameError(f"{self.path}: no frame within {self._tol_s:.4f} s of t={s:.4f} s")

    def _note(self, pts: int, key: bool) -> None:
        if key:
            i = bisect.bisect_left(self._keys, pts)
            if i == len(self._keys) or self._keys[i] != pts:
                self._keys.insert(i, pts)
            self._last_key = pts
        self._pos = pts
