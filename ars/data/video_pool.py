"""A few video files kept open between frame requests (opening costs about as much as decoding a frame).

LeRobot v3 stores several episodes per file, so the pool is keyed by file, not by episode, and bounded:
a batch that opens thousands of trajectories holds at most ``max_open`` idle files. A decoder is lent to
one caller at a time (thread-safe); a second caller of the same file meanwhile gets its own.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ars.data.video_decoder import VideoDecoder


class VideoPool:
    """Idle :class:`VideoDecoder` objects by (path, fps), least recently used closed first.

    Args:
        max_open: idle decoders kept open; 0 closes each one after use.
        threads: decoder threads of the decoders it opens (see :class:`VideoDecoder`).
    """

    def __init__(self, max_open: int = 4, threads: int = 1) -> None:
        self.max_open = max_open
        self.threads = threads
        self._idle: OrderedDict[tuple[Path, float], list[VideoDecoder]] = OrderedDict()
        self._lock = threading.Lock()

    @contextmanager
    def borrow(self, path: Path, fps: float) -> Iterator[VideoDecoder]:
        """An open decoder of ``path``, returned to the pool afterwards (closed if it failed)."""
        key = (Path(path), float(fps))
        with self._lock:
            free = self._idle.get(key)
            dec = free.pop() if free else None
            if free is not None and not free:
                del self._idle[key]
        if dec is None:
            dec = VideoDecoder(key[0], key[1], threads=self.threads)
        try:
            yield dec
        except BaseException:
            dec.close()  # its state after an error is unknown
            raise
        self._give_back(key, dec)

    def _give_back(self, key: tuple[Path, float], dec: VideoDecoder) -> None:
        closing = []
        with self._lock:
            self._idle.setdefault(key, []).append(dec)
            self._idle.move_to_end(key)
            while sum(len(v) for v in self._idle.values()) > self.max_open:
                k, free = next(iter(self._idle.items()))
                closing.append(free.pop(0))
                if not free:
                    del self._idle[k]
        for d in closing:
            d.close()

    def __getstate__(self) -> dict:
        return {"max_open": self.max_open, "threads": self.threads}  # open files do not travel

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state)

    def idle(self) -> int:
        """Decoders open and not lent out."""
        with self._lock:
            return sum(len(v) for v in self._idle.values())

    def close(self) -> None:
        """Close every idle decoder (lent ones close when given back, if the pool is then over its cap)."""
        with self._lock:
            decs = [d for v in self._idle.values() for d in v]
            self._idle.clear()
        for d in decs:
            d.close()
