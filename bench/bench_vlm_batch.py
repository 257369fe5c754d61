"""Benchmark: VLMClient batch throughput and memory against a loopback TEST DOUBLE server in its own process.

The server (``bench/loopback_process.py``; a test double, not a model) waits ``latency`` seconds per
chat request, a stand-in for generation time, and answers a canned ``"ok"``. It runs in a separate
process, so its work is not charged to the client's interpreter. Two measurements, each printed beside
its target:

1. Throughput. For concurrency 1, 8, 64 and 256, one ``VLMClient`` with ``cfg.concurrency`` = that
   level serves that many agents, each sending ``waves`` requests one after the other (the next when
   the previous answer is in, as an ARS episode does); each request carries one 256x256 PNG (random
   pixels, encoded once per level, ~263 kB as a data URL). One untimed warm-up wave opens the
   connections first (its seconds are printed). Achieved requests/s is compared with the latency-bound
   ideal ``concurrency / latency``. Target: >= 90 % of the ideal at 64 and 256, in steady state.
   ``--driver queued`` instead queues all ``waves x concurrency`` requests at once behind the client's
   semaphore (the driver of earlier versions; every body is built before the first answer is in).
   Beside each figure: client CPU per request and the share of one core it used, the server's CPU, the
   TCP connections the server accepted and the most requests it saw in flight, so a miss can be placed.
2. Memory. ``score_episodes`` scores 2,000 synthetic trajectories (no video: frames come from a pool
   of 8 synthetic 256x256 frames) with a synthetic scorer (a TEST DOUBLE too) that makes 1-3 chat
   requests per episode through one shared ``VLMClient``, encoding each request's frame, and writes a
   real score cache into a temporary directory. It runs in a fresh spawned process whose RSS is
   sampled every 0.5 s. Target: flat memory, i.e. RSS after 100 % of episodes exceeds RSS after 25 %
   by no more than max(16 MiB, 5 %) (a leak of one encoded image per episode would add ~390 MiB over
   the last 1,500 episodes; the threshold is ~11 KiB per episode). Its request rate is printed for
   information only: a PNG encoded per request (~10-15 ms of CPU for these random-pixel frames, in a
   worker thread as the shipped scorers do) makes that run CPU-bound below its ideal on 2 cores.

History: the first version of this script served ``tests/loopback_server.py``'s ``ScriptedOpenAIServer``
(a ``ThreadingHTTPServer``) inside the client's own process and sent only 2 waves per level; it reached
82 % of the ideal at concurrency 64. Two things held that figure down besides the client: with 2 waves
the first wave's set-up (64 TCP connects, 64 server threads started) weighs on half the requests, and
the server's sleeping threads and request parsing shared the client's GIL on 2 cores. ``--server
threading`` still runs that server, now in its own process, for comparison.

The client, before and after (concurrency 256, 2 cores): the shipped client cost 5.7-7 ms of one core per
request and topped out near 140-220 requests/s (53-63 % of the ideal). Its time went to openai's default
httpx pool (at most 100 idle keep-alive connections, so above that every wave closed and reopened the
surplus; its bookkeeping scans every connection on each event), the SDK's per-request walk of the
params, and ``json.dumps`` escaping each ~263 kB data URL (~1 ms). ``ars.vlm.client`` now runs on
openai's aiohttp transport with a pool sized to ``vlm.concurrency``, posts the body itself, and splices
the images into the JSON unescaped (``ars.vlm.request_body``): about 2.8-3.3 ms per request.

No asserts; prints PASS/FAIL verdicts. Run (3-4 minutes at the defaults):
  .venv/bin/python bench/bench_vlm_batch.py [--latency 1.0] [--waves 20] [--episodes 2000]
Profile the client at one level (cProfile; slows the client, so its rate is not a figure):
  .venv/bin/python bench/bench_vlm_batch.py --profile 256 --waves 5
"""

from __future__ import annotations

import argparse
import asyncio
import cProfile
import io
import multiprocessing as mp
import pstats
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import psutil

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(1, str(Path(__file__).resolve().parent))  # loopback_process; it appends tests/ itself

from loopback_process import LoopbackProcess  # noqa: E402

from ars.data.episode_score import EpisodeScore  # noqa: E402
from ars.data.trajectory import EpisodeKey, Trajectory  # noqa: E402
from ars.scoring.batch import score_episodes  # noqa: E402
from ars.scoring.score_cache import ScoreCache  # noqa: E402
from ars.vlm.client import VLMClient  # noqa: E402
from ars.vlm.config import VLMConfig  # noqa: E402

TARGET_FRACTION = 0.90
TARGET_LEVELS = (64, 256)
MIB = 2**20


# --------------------------------------------------------------------------------------- throughput


async def _burst(url: str, concurrency: int, n: int, driver: str = "agents") -> tuple[float, float, float]:
    """(seconds, client CPU seconds) of ``n`` requests in steady state, and the warm-up wave's seconds.

    The warm-up wave (``concurrency`` requests, untimed in the figures) opens the keep-alive connections:
    opening 256 at once costs the first wave 1-2 s on this machine, a one-off per client process that
    is not the steady state the target is about; its time is printed beside the figures.
    """
    cfg = VLMConfig(model="test-model", base_url=url, concurrency=concurrency, max_retries=0)
    frame = np.random.default_rng(0).integers(0, 256, (256, 256, 3), dtype=np.uint8)
    async with VLMClient(cfg) as client:
        messages = [
            {"role": "user", "content": [{"type": "text", "text": "frame"}, client.image_part(frame)]}
        ]
        t0 = time.perf_counter()
        await asyncio.gather(*(client.chat(messages, agent="warm-up") for _ in range(concurrency)))
        warm = time.perf_counter() - t0
        t0, cpu0 = time.perf_counter(), time.process_time()  # client set-up and image encoding left out
        if driver == "agents":
            await asyncio.gather(*(_agent(client, messages, n // concurrency) for _ in range(concurrency)))
        else:  # "queued": all n requests at once, queued behind the client's concurrency semaphore
            await asyncio.gather(*(client.chat(messages, agent="bench") for _ in range(n)))
        return time.perf_counter() - t0, time.process_time() - cpu0, warm


async def _agent(client: VLMClient, messages: list[dict[str, Any]], turns: int) -> None:
    """One episode's agent: ``turns`` requests, each sent when the previous answer is in (as ARS does)."""
    for _ in range(turns):
        await client.chat(messages, agent="bench")


def _busy_cores() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine so far, every process included."""
    t = psutil.cpu_times()
    total = sum(t)
    return total - t.idle - getattr(t, "iowait", 0.0), total


def _throughput_level(
    server: LoopbackProcess, concurrency: int, waves: int, latency: float, driver: str
) -> bool | None:
    n = waves * concurrency
    server_proc = psutil.Process(server.pid)
    server.reset()
    scpu0, (busy0, _) = sum(server_proc.cpu_times()[:2]), _busy_cores()
    seconds, cpu, warm = asyncio.run(_burst(server.url, concurrency, n, driver))
    scpu = sum(server_proc.cpu_times()[:2]) - scpu0
    others = (_busy_cores()[0] - busy0 - cpu - scpu) / seconds  # cores used by everything else
    st = server.stats()
    achieved, ideal = n / seconds, concurrency / latency
    frac = achieved / ideal
    verdict: bool | None = None
    if concurrency in TARGET_LEVELS:
        verdict = frac >= TARGET_FRACTION
        target = f"(target >= {TARGET_FRACTION:.0%}: {'PASS' if verdict else 'FAIL'})"
    else:
        target = "(reference, no target)"
    print(
        f"concurrency {concurrency:>3}: {n:>5} requests ({waves} waves) in {seconds:6.2f} s = "
        f"{achieved:7.2f} req/s = {frac:6.1%} of ideal {ideal:.1f} {target}; after an untimed "
        f"warm-up wave ({concurrency} requests, connections opened) of {warm:.2f} s"
    )
    print(
        f"    client CPU {cpu / n * 1e3:5.2f} ms/request ({cpu / seconds:5.1%} of one core; one free core "
        f"would cap it at {n / cpu:6.1f} req/s); server CPU {scpu / seconds:5.1%} of one core "
        f"(warm-up included, as in the server's counts); other "
        f"processes {others:4.2f} of {psutil.cpu_count()} cores; server: {st.get('requests')} answered, "
        f"{st.get('images', '?')} images, {st.get('connections', '?')} connections accepted, "
        f"at most {st.get('max_in_flight')} in flight"
    )
    return verdict


def _profile_level(server: LoopbackProcess, concurrency: int, waves: int, top: int = 30) -> None:
    n = waves * concurrency
    prof = cProfile.Profile()
    prof.enable()
    seconds, _, _ = asyncio.run(_burst(server.url, concurrency, n))
    prof.disable()
    print(f"PROFILE concurrency {concurrency}: {n} requests in {seconds:.2f} s under cProfile (slowed)")
    for key in ("tottime", "cumulative"):
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).strip_dirs().sort_stats(key).print_stats(top)
        print(f"---- top {top} by {key} ----")
        print(buf.getvalue().split("\n", 6)[-1])


# ------------------------------------------------------------------------------------------- memory


def _frame_pool(n: int = 8) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    return [rng.integers(0, 256, (256, 256, 3), dtype=np.uint8) for _ in range(n)]


def _trajectories(n: int, pool: list[np.ndarray]) -> dict[EpisodeKey, Trajectory]:
    """``n`` Trajectory objects sharing one small pool of frames (no video, no per-episode arrays)."""

    def frames(idx: np.ndarray) -> np.ndarray:
        return np.stack([pool[int(i) % len(pool)] for i in idx])

    def no_feature(name: str) -> np.ndarray:
        raise KeyError(name)

    out = {}
    for i in range(n):
        key = EpisodeKey("synthetic", i, i)
        out[key] = Trajectory(
            key=key,
            n_frames=40 + i % 50,
            fps=10.0,
            size=(256, 256),
            camera="synthetic",
            instruction="put the block in the bowl",
            source="rollout" if i % 2 else "demo",
            outcome=bool(i % 3),
            _frames=frames,
            _feature=no_feature,
            fingerprint=f"syn{i:05d}",
        )
    return out


class SyntheticScorer:
    """TEST DOUBLE scorer (no model): 1-3 chat requests per episode through one shared VLMClient, each
    with one frame encoded in a worker thread; returns linear progress at frames 0, the asked ones, T."""

    name = "synthetic_bench_double"
    version = "0"

    def __init__(self, cfg: VLMConfig, total: int, on_mark: Any) -> None:
        self.cfg, self.total, self.on_mark = cfg, total, on_mark
        self.client: VLMClient | None = None
        self.done = self.requests = 0
        self.marks = {int(total * q / 4): q * 25 for q in range(1, 5)}

    def provenance(self) -> dict[str, Any]:
        return {"scorer": self.name, "version": self.version, "model": self.cfg.model}

    async def ascore(self, traj: Trajectory) -> EpisodeScore:
        if self.client is None:  # made on the batch's event loop
            self.client = VLMClient(self.cfg)
        k = 1 + traj.key.index % 3
        frames = sorted({round(traj.last_frame * (j + 1) / (k + 1)) for j in range(k)})
        for f in frames:
            frame = traj.frames_at(np.array([f]))[0]
            # encoded off the event loop, as the shipped scorers do (PIL releases the GIL while it encodes)
            part = await asyncio.to_thread(self.client.image_part, frame)
            messages = [{"role": "user", "content": [{"type": "text", "text": f"frame {f}"}, part]}]
            await self.client.chat(messages, agent="bench")
            self.requests += 1
        native = [0, *[f for f in frames if 0 < f < traj.last_frame], traj.last_frame]
        progress = [f / traj.last_frame for f in native]
        self.done += 1
        if self.done in self.marks:
            self.on_mark(self.marks[self.done])
        return EpisodeScore(traj.key.index, native, progress, provenance=self.provenance())

    async def aclose(self) -> None:
        if self.client is not None:
            await self.client.aclose()
            self.client = None


def _vm_hwm() -> int | None:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return None


def _memory_child(url: str, episodes: int, concurrency: int, out: Any) -> None:
    """Body of the spawned process: score the episodes, sampling this process's RSS."""
    proc = psutil.Process()
    samples: list[int] = []
    marks: dict[int, int] = {}
    stop = threading.Event()

    def sampler() -> None:
        while not stop.wait(0.5):
            samples.append(proc.memory_info().rss)

    pool = _frame_pool()
    trajs = _trajectories(episodes, pool)
    cfg = VLMConfig(model="test-model", base_url=url, concurrency=concurrency, max_retries=0)
    scorer = SyntheticScorer(cfg, episodes, lambda pct: marks.__setitem__(pct, proc.memory_info().rss))
    start_rss = proc.memory_info().rss
    thread = threading.Thread(target=sampler, daemon=True)
    thread.start()
    with tempfile.TemporaryDirectory(prefix="bench_vlm_cache_") as tmp:
        cache = ScoreCache(Path(tmp), scorer.provenance())
        t0, cpu0 = time.perf_counter(), time.process_time()
        scores = score_episodes(
            list(trajs), trajs.__getitem__, scorer, cache, progress=False, concurrency=concurrency
        )
        seconds, cpu = time.perf_counter() - t0, time.process_time() - cpu0
        files = sum(1 for _ in cache.dir.rglob("*-syn*.json"))
    stop.set()
    thread.join()
    ok = sum(s.status == "ok" for s in scores.values())
    out.put(
        {
            "start_rss": start_rss,
            "samples": samples,
            "marks": marks,
            "hwm": _vm_hwm(),
            "seconds": seconds,
            "cpu": cpu,
            "ok": ok,
            "failed": [s.error for s in scores.values() if s.status != "ok"][:3],
            "files": files,
            "requests": scorer.requests,
        }
    )


def _memory(url: str, episodes: int, concurrency: int, latency: float) -> bool:
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_memory_child, args=(url, episodes, concurrency, q))
    p.start()
    r = q.get()
    p.join()
    marks = r["marks"]
    peak = max([*r["samples"], *marks.values(), r["start_rss"]])
    ideal_s = r["requests"] * latency / concurrency
    print(
        f"memory: {episodes} synthetic trajectories scored by score_episodes (concurrency {concurrency}, "
        f"latency {latency:g} s): {r['ok']} ok, {r['files']} cache files, {r['requests']} requests in "
        f"{r['seconds']:.1f} s = {r['requests'] / r['seconds']:.1f} req/s "
        f"({ideal_s / r['seconds']:.1%} of ideal {concurrency / latency:.1f}); client CPU "
        f"{r['cpu'] / r['requests'] * 1e3:.2f} ms/request, {r['cpu'] / r['seconds']:.1%} of one core"
    )
    if r["failed"]:
        print(f"    first failures: {r['failed']}")
    at = [marks.get(q) for q in (25, 50, 75, 100)]
    if None in at:
        print(f"    progress marks missing ({marks}); the scorer did not finish every episode")
        return False
    growth = at[3] - at[0]
    allowed = max(16 * MIB, 0.05 * at[0])
    flat = growth <= allowed and r["ok"] == episodes
    per_ep = growth / (episodes * 0.75) / 1024
    print(
        f"peak RSS {peak / MIB:.0f} MiB (VmHWM {r['hwm'] / MIB:.0f} MiB; "
        f"{r['start_rss'] / MIB:.0f} MiB before scoring, {len(r['samples'])} samples every 0.5 s); "
        "RSS at 25/50/75/100 %: "
        + " / ".join(f"{v / MIB:.0f}" for v in at)
        + f" MiB; growth 25->100 % {growth / MIB:+.1f} MiB = {per_ep:+.1f} KiB/episode "
        f"(target <= {allowed / MIB:.0f} MiB, flat: {'PASS' if flat else 'FAIL'})"
    )
    return flat


# --------------------------------------------------------------------------------------------- main


def main() -> None:
    ap = argparse.ArgumentParser(
        description="VLMClient batch throughput and memory vs a loopback test double"
    )
    ap.add_argument("--latency", type=float, default=1.0, help="seconds the server waits per request")
    ap.add_argument("--waves", type=int, default=20, help="requests per level = waves x concurrency")
    ap.add_argument("--levels", default="1,8,64,256", help="comma-separated concurrency levels")
    ap.add_argument("--episodes", type=int, default=2000, help="trajectories for the memory run (0: skip)")
    ap.add_argument("--episode-concurrency", type=int, default=64, help="episodes (and requests) in flight")
    ap.add_argument("--server", choices=("asyncio", "threading"), default="asyncio")
    ap.add_argument(
        "--driver",
        choices=("agents", "queued"),
        default="agents",
        help="agents: `concurrency` agents, each sending its next request when its answer is in (how "
        "ARS episodes query); queued: all requests at once behind the client's semaphore (the old driver)",
    )
    ap.add_argument("--profile", type=int, default=None, help="only cProfile the client at this concurrency")
    args = ap.parse_args()
    levels = [int(x) for x in args.levels.split(",") if x]

    with LoopbackProcess(args.latency, kind=args.server) as server:
        print(
            f"server: loopback TEST DOUBLE (not a model), {args.server} kind, in its own process "
            f"(pid {server.pid}); simulated model latency {args.latency:g} s per request; "
            f"one 256x256 PNG per request; {psutil.cpu_count()} CPUs; driver: {args.driver}"
        )
        print("client: ars.vlm.client.VLMClient as shipped")
        if args.profile is not None:
            _profile_level(server, args.profile, args.waves)
            return
        verdicts = [_throughput_level(server, c, args.waves, args.latency, args.driver) for c in levels]
        flat = None
        if args.episodes:
            flat = _memory(server.url, args.episodes, args.episode_concurrency, args.latency)
    checks = [v for v in verdicts if v is not None] + ([flat] if flat is not None else [])
    waves_ok = args.waves >= 20
    print(
        f"verdict: {sum(checks)}/{len(checks)} targets met"
        + ("" if waves_ok else f" (only {args.waves} waves: the targets ask for >= 20)")
        + f"; command: .venv/bin/python bench/bench_vlm_batch.py {' '.join(sys.argv[1:])}".rstrip()
    )


if __name__ == "__main__":
    main()
