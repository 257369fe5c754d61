"""The endpoints' circuit breakers shared by every Ray scoring actor of a run.

One :class:`HealthBoard` actor holds the run's :class:`~ars.vlm.health.EndpointHealth`; each scoring
actor's clients talk to a :class:`SharedHealth`, which sends every request outcome to the board (without
waiting) and mirrors the board's out-of-rotation set, refreshed at most every ``refresh_s`` seconds without
blocking the actor's event loop. So the consecutive-failure count is over all actors' requests, and an
endpoint one actor's failures took out is out for all of them within about a second.
"""

from __future__ import annotations

import time
from typing import Any

from ars.vlm.health import EndpointHealth


class HealthBoard:
    """The Ray actor (wrapped with ``ray.remote`` by the executor) holding the shared breakers."""

    def __init__(self, threshold: int) -> None:
        self.health = EndpointHealth(threshold)

    def record(self, url: str, ok: bool, reason: str = "") -> None:
        self.health.record(url, ok, reason)

    def opened(self) -> dict[str, str]:
        return dict(self.health.opened)


class SharedHealth:
    """:class:`~ars.vlm.health.Health` backed by a :class:`HealthBoard` actor handle."""

    def __init__(self, board: Any, refresh_s: float = 1.0) -> None:
        self.board = board
        self.refresh_s = refresh_s
        self.mirror = EndpointHealth(0)  # never opens by itself: only what the board says
        self._pending: Any = None
        self._asked = 0.0

    def _refresh(self) -> None:
        """Take the board's answer when it has come (never waits), and ask again every ``refresh_s``."""
        if self._pending is not None:
            if not self._pending.done():
                return
            try:
                self.mirror.merge(self._pending.result())
            except Exception:  # noqa: BLE001 - the board is being restarted; ask again later
                pass
            self._pending = None
        if time.monotonic() - self._asked >= self.refresh_s:
            self._pending = self.board.opened.remote().future()  # a concurrent.futures.Future
            self._asked = time.monotonic()

    def is_open(self, url: str) -> bool:
        self._refresh()
        return self.mirror.is_open(url)

    def reason(self, url: str) -> str:
        return self.mirror.reason(url)

    def record(self, url: str, ok: bool, reason: str = "") -> None:
        self.board.record.remote(url, ok, reason)
