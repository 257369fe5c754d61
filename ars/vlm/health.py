"""Circuit breakers of a run's VLM endpoints: which endpoints are still in rotation.

An endpoint whose requests fail every retry (unreachable, 5xx, 429 that never clears, timeouts)
``threshold`` times in a row is taken out of rotation for the rest of the run: its clients fail at once
instead of spending minutes in backoff, the scorers send new episodes to the endpoints left, and a batch
with none left stops (``ars.scoring.batch``). A success resets the count. There is no half-open state: a
run that lost an endpoint is rerun once the server is back (finished episodes are cached).

:class:`EndpointHealth` keeps the state in this process. With ``curation.executor=ray`` every actor holds
a :class:`ars.scoring.ray_health.SharedHealth` instead, which mirrors one Ray actor holding this class, so
all workers agree on which endpoints are out.
"""

from __future__ import annotations

from typing import Any, Protocol


class Health(Protocol):
    """What a VLM client asks and tells about its endpoint (keyed by ``base_url``)."""

    def is_open(self, url: str) -> bool: ...

    def reason(self, url: str) -> str: ...

    def record(self, url: str, ok: bool, reason: str = "") -> None: ...


class EndpointHealth:
    """Consecutive infrastructure failures per endpoint; ``threshold`` 0 disables the breaker."""

    def __init__(self, threshold: int = 5) -> None:
        if isinstance(threshold, bool) or not isinstance(threshold, int) or threshold < 0:
            raise ValueError(f"breaker threshold must be an integer >= 0, got {threshold!r}")
        self.threshold = threshold
        self.failures: dict[str, int] = {}
        self.opened: dict[str, str] = {}  # url -> the last error before it was taken out

    def is_open(self, url: str) -> bool:
        """True when ``url`` is out of rotation."""
        return url in self.opened

    def reason(self, url: str) -> str:
        return self.opened.get(url, "")

    def record(self, url: str, ok: bool, reason: str = "") -> None:
        """One finished request (``ok``) or one that failed every retry (``reason``: its last error)."""
        if ok:
            self.failures[url] = 0
            return
        n = self.failures.get(url, 0) + 1
        self.failures[url] = n
        if self.threshold and n >= self.threshold and url not in self.opened:
            self.opened[url] = f"{n} consecutive requests failed every retry; last error: {reason}"

    def snapshot(self) -> dict[str, Any]:
        """``{"opened": {url: reason}, "failures": {url: n}}``: plain data, for Ray and reports."""
        return {"opened": dict(self.opened), "failures": dict(self.failures)}

    def merge(self, opened: dict[str, str]) -> None:
        """Take over endpoints that other workers took out of rotation."""
        for url, why in opened.items():
            self.opened.setdefault(url, why)
