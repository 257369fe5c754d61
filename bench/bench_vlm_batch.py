"""Benchmark: VLMClient batch throughput against the loopback test server with a simulated model latency.

Each request waits ``latency`` seconds on the server (a stand-in for generation time) and carries one
small image, so the figure shows client-side overhead and whether ``concurrency`` really overlaps
requests. Prints achieved requests/s as a fraction of the latency-bound ideal (concurrency / latency).
No asserts. Run: .venv/bin/python bench/bench_vlm_batch.py [latency_s] [requests_per_level]
"""

from __future__ import annotations

import asyncio
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
# tests/ after the repository: its tests/ars/<name> folders would shadow the ars.<name> packages
sys.path.append(str(Path(__file__).resolve().parents[1] / "tests"))

from loopback_server import ScriptedOpenAIServer, completion  # noqa: E402

from ars.vlm.client import VLMClient  # noqa: E402
from ars.vlm.config import VLMConfig  # noqa: E402


async def _run(url: str, concurrency: int, n: int) -> float:
    cfg = VLMConfig(model="test-model", base_url=url, concurrency=concurrency, max_retries=0)
    frame = np.random.default_rng(0).integers(0, 256, (256, 256, 3), dtype=np.uint8)
    async with VLMClient(cfg) as client:
        messages = [
            {"role": "user", "content": [{"type": "text", "text": "frame"}, client.image_part(frame)]}
        ]
        t0 = time.perf_counter()
        await asyncio.gather(*(client.chat(messages, agent="bench") for _ in range(n)))
        return time.perf_counter() - t0


def main() -> None:
    latency = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    fixed_n = int(sys.argv[2]) if len(sys.argv) > 2 else None
    with ScriptedOpenAIServer(latency_s=latency, default=completion("ok")) as server:
        print(f"simulated model latency {latency:.2f} s per request, one 256x256 PNG per request")
        for concurrency in (1, 8, 64):
            n = fixed_n or max(4, 2 * concurrency)
            seconds = asyncio.run(_run(server.url, concurrency, n))
            achieved = n / seconds
            ideal = concurrency / latency
            print(
                f"concurrency {concurrency:>3}: {n:>4} requests in {seconds:6.2f} s = {achieved:7.2f} req/s, "
                f"{achieved / ideal:6.1%} of the ideal {ideal:.1f} req/s (server saw at most "
                f"{server.max_in_flight} in flight)"
            )
            server.max_in_flight = 0


if __name__ == "__main__":
    main()
