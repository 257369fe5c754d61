"""The base of the scorers that ask a VLM (ARS, GVL, TOPReward): the ``score`` / ``ascore`` / ``aclose``
surface the batch runner uses, and the client one episode borrows for its queries.

``score`` (a lone call) gets a client of its own, closed when the episode ends; ``ascore`` (an episode of a
batch) borrows the batch's shared client for its endpoint, closed by ``aclose`` when the batch ends. A
subclass writes ``_run(trajectory, shared)`` and takes its client with ``async with self._client_for(...)``.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import TYPE_CHECKING, Any

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory

if TYPE_CHECKING:
    from ars.scorers.vlm_endpoint import Endpoints


class VlmScorer:
    """A scorer whose answers come from a VLM endpoint; ``endpoints`` is None only for an offline client."""

    name: str
    version: str
    endpoints: Endpoints | None = None

    def provenance(self) -> dict[str, Any]:
        raise NotImplementedError

    async def _run(self, trajectory: Trajectory, shared: bool) -> EpisodeScore:
        raise NotImplementedError

    async def ascore(self, trajectory: Trajectory) -> EpisodeScore:
        """Score one episode of a batch on the batch's shared client."""
        return await self._run(trajectory, shared=True)

    def score(self, trajectory: Trajectory) -> EpisodeScore:
        """Score one episode on a client made (and closed) for this call."""
        return asyncio.run(self._run(trajectory, shared=False))

    async def aclose(self) -> None:
        """Close the batch's shared clients (``ars.scoring.batch`` calls this when a batch ends)."""
        if self.endpoints is not None:
            await self.endpoints.aclose()

    def _client(self, trajectory: Trajectory, shared: bool) -> Any:
        """The episode's client: the batch's shared one for its endpoint, or one made for it. With
        ``vlm.extra_endpoints`` episodes are spread over the endpoints by episode index."""
        assert self.endpoints is not None, f"{type(self).__name__} has no endpoint: override _client"
        return self.endpoints.client(trajectory, shared)

    @asynccontextmanager
    async def _client_for(self, trajectory: Trajectory, shared: bool) -> AsyncIterator[Any]:
        """The episode's client for the ``async with`` block; a client not shared by a batch is closed."""
        client = self._client(trajectory, shared)
        try:
            yield client
        finally:
            if self.endpoints is None:
                await client.aclose()
            else:
                await self.endpoints.release(client)

    def _failed(self, index: int, why: str, usage: dict, extra: dict[str, Any]) -> EpisodeScore:
        """A failed score for episode ``index`` with this scorer's provenance, the usage spent so far and
        ``extra`` (e.g. ``{"infrastructure": True}`` for an endpoint failure batch reruns retry)."""
        score = EpisodeScore.failed(index, why, self.provenance())
        score.usage, score.extra = usage, extra
        return score
