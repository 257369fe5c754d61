"""The VLM endpoint(s) a scorer (ARS, GVL, TOPReward) talks to, built from the top-level ``vlm`` config
group: one client per endpoint shared by the episodes of a batch (its
concurrency cap and token budget hold per endpoint and run), a client of its own for a lone ``score``
call, and episodes spread over ``vlm.extra_endpoints`` by global episode index. The endpoints share one
circuit breaker (:mod:`ars.vlm.health`): an episode whose endpoint is out of rotation goes to the next one
still in it, and :meth:`Endpoints.unavailable` tells the batch when none is left.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ars.data.trajectory import Trajectory
from ars.vlm.client import VLMClient
from ars.vlm.config import VLMConfig
from ars.vlm.errors import EndpointOutOfRotation
from ars.vlm.health import EndpointHealth, Health

ORACLE = "sim_oracle"


class Endpoints:
    """Validated endpoint configs and their shared clients; ``scorer`` names the scorer in errors."""

    def __init__(self, vlm: dict | None, scorer: str) -> None:
        if not vlm or not vlm.get("name"):
            raise ValueError(
                f"{scorer} needs a VLM endpoint: add vlm=qwen36_27b_vllm (a vLLM server) or "
                "vlm=openai_compatible (any OpenAI-compatible server)"
            )
        if vlm["name"] == ORACLE:
            raise ValueError(
                f"{scorer} needs a real VLM endpoint; vlm=sim_oracle is a test double that only plays the "
                "ARS tool workflow: use vlm=qwen36_27b_vllm or vlm=openai_compatible"
            )
        self.name = str(vlm["name"])
        extra = list(vlm.get("extra_endpoints") or [])
        fields = {k: v for k, v in vlm.items() if k not in ("name", "extra_endpoints")}
        self.config = VLMConfig.from_dict(fields)
        self.configs = [self.config, *(replace(self.config, base_url=str(u)) for u in extra)]
        self._shared: dict[int, VLMClient] = {}
        self.health: Health = EndpointHealth(self.config.breaker_failures)

    def use_health(self, health: Health) -> None:
        """Share ``health`` (e.g. one board for all Ray workers) instead of this process's own."""
        self.health = health
        for client in self._shared.values():
            client.health = health

    def unavailable(self) -> str | None:
        """None while an endpoint is in rotation; else why every one is out (one line per endpoint)."""
        urls = [c.base_url for c in self.configs]
        if not all(self.health.is_open(u) for u in urls):
            return None
        return "; ".join(f"{u}: {self.health.reason(u)}" for u in urls)

    def provenance(self) -> dict[str, Any]:
        """What the server sees and what changes its answers (no API key: only its variable's name)."""
        return {
            "name": self.name,
            **self.config.request_settings(),
            "extra_endpoints": [c.base_url for c in self.configs[1:]],
        }

    def client(self, trajectory: Trajectory, shared: bool) -> VLMClient:
        """The client for this episode: the batch's shared one for its endpoint, or a new one."""
        n = len(self.configs)
        first = trajectory.key.index % n
        up = [j % n for j in range(first, first + n) if not self.health.is_open(self.configs[j % n].base_url)]
        if not up:
            url = self.configs[first].base_url
            raise EndpointOutOfRotation(url, self.health.reason(url))
        i = up[0]
        if not shared:
            return VLMClient(self.configs[i], health=self.health)
        if i not in self._shared:
            self._shared[i] = VLMClient(self.configs[i], health=self.health)
        return self._shared[i]

    async def release(self, client: VLMClient) -> None:
        """Close a client made for one call; shared clients stay open until :meth:`aclose`."""
        if client not in self._shared.values():
            await client.aclose()

    async def aclose(self) -> None:
        """Close the shared clients (``ars.scoring.batch`` calls ``aclose`` when a batch ends)."""
        for client in self._shared.values():
            await client.aclose()
        self._shared = {}


def encode_frames(trajectory: Trajectory, frames: list[int], client: Any) -> dict[int, dict]:
    """{frame: image part} for the given original frame indices, each decoded and encoded once."""
    arr = trajectory.frames_at(np.asarray(frames, dtype=np.int64))  # (N, H, W, 3) uint8
    return {f: client.image_part(arr[i]) for i, f in enumerate(frames)}
