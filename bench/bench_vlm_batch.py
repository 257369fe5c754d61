"""Benchmark: VLMClient batch throughput and memory against a loopback TEST DOUBLE server in its own process.

The server (``bench/loopback_process.py``; a test double, not a model) waits ``latency`` seconds per
chat request, a stand-in for generation time, and answers a canned ``"ok"``. It runs in a separate
process, so its work is not charged to the client's interpreter. Two measurements, each printed beside
its target:

1. Throughput. For concurrency 1, 8, 64 and 256, ``waves x concurrency`` requests (20 waves by default)
   go through one ``VLMClient`` with ``cfg.concurrency`` = that level; each carries one 256x256 PNG
   (random pixels, encoded once per level, ~263 kB as a data URL). Achieved requests/s is compared with
   the latency-bound ideal ``concurrency / latency``. Target: >= 90 % of the ideal at 64 and 256.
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

What binds now: the client's CPU. Each request costs the shipped client about 4.5-7 ms of one core on
the 2-core development machine (JSON-escaping the ~263 kB data URL, openai's per-request transform of
the params, httpx's pool bookkeeping, which grows with the number of connections), so one process
tops out near 140-220 requests/s: enough for concurrency 64 at 1 s latency, not for 256. The line under
each level prints that cost and the cap it implies; ``--patched-client`` measures a recommended change
(a monkeypatch, clearly labelled; see ``patch_client``).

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


# ------------------------------------------------------------- MONKEYPATCH (bench only, --patched-client)


def patch_client(client: VLMClient, transport: str = "aiohttp") -> VLMClient:
    """MONKEYPATCH, bench only: what ``--patched-client`` measures; NOT the shipped ars/vlm/client.py.

    Mirrors the change recommended for ``VLMClient`` (see the report that came with this script):

    1. An HTTP pool sized to ``cfg.concurrency`` (openai's default keeps only 100 idle keep-alive
       connections, so above that every wave closes and reopens the surplus). ``transport="aiohttp"``
       also moves it onto openai's aiohttp transport (``openai.DefaultAioHttpClient``; aiohttp is already
       installed here, pulled in by ``datasets`` -> ``fsspec[http]``): the default httpx pool scans all
       its connections on every request event, which costs more the higher the concurrency.
    2. Chat requests sent with ``AsyncOpenAI.post`` instead of ``chat.completions.create``: skips the
       SDK's per-request walk of the params against their TypedDicts (an identity transform for the
       plain dicts VLMClient sends); ``extra_body`` is merged into the body, as ``create`` does.
    3. aiohttp only: openai's vendored aiohttp transport reports a refused connection as a connect
       *timeout*; it is turned back into a connection error so the client's message stays right.
    """
    import openai
    from openai.types.chat import ChatCompletion

    if transport not in ("httpx", "aiohttp"):
        raise ValueError(f"transport {transport!r} is unknown; use httpx or aiohttp")
    cfg, old = client.cfg, client._oa
    limits = type(openai.DEFAULT_CONNECTION_LIMITS)(
        max_connections=max(1000, cfg.concurrency), max_keepalive_connections=cfg.concurrency
    )
    http_cls = openai.DefaultAioHttpClient if transport == "aiohttp" else openai.DefaultAsyncHttpxClient
    oa = openai.AsyncOpenAI(
        base_url=cfg.base_url,
        api_key=old.api_key,
        timeout=cfg.timeout_s,
        max_retries=0,
        http_client=http_cls(limits=limits, timeout=cfg.timeout_s),
    )

    async def create(**kw: Any) -> Any:
        extra = kw.pop("extra_body", None) or {}
        try:
            return await oa.post("/chat/completions", body={**kw, **extra}, cast_to=ChatCompletion)
        except openai.APITimeoutError as e:
            root = _root_cause(e)
            if isinstance(root, OSError) and not isinstance(root, TimeoutError):
                raise openai.APIConnectionError(request=e.request) from root
            raise

    oa.chat.completions.create = create  # the instance attribute shadows the SDK method
    client._oa = oa  # ``old`` owns no connection yet; it is dropped unused
    return client


def _root_cause(e: BaseException) -> BaseException:
    while e.__cause__ is not None:
        e = e.__cause__
    return e


def _make_client(cfg: VLMConfig, patched: str | None) -> VLMClient:
    client = VLMClient(cfg)
    return patch_client(client, patched) if patched else client


# --------------------------------------------------------------------------------------- throughput


async def _burst(url: str, concurrency: int, n: int, patched: str | None) -> tuple[float, float]:
    cfg = VLMConfig(model="test-model", base_url=url, concurrency=concurrency, max_retries=0)
    frame = np.random.default_rng(0).integers(0, 256, (256, 256, 3), dtype=np.uint8)
    async with _make_client(cfg, patched) as client:
        messages = [
            {"role": "user", "content": [{"type": "text", "text": "frame"}, client.image_part(frame)]}
        ]
        t0, cpu0 = time.perf_counter(), time.process_time()  # client set-up and image encoding left out
        await asyncio.gather(*(client.chat(messages, agent="bench") for _ in range(n)))
        return time.perf_counter() - t0, time.process_time() - cpu0


def _busy_cores() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine so far, every process included."""
    t = psutil.cpu_times()
    total = sum(t)
    return total - t.idle - getattr(t, "iowait", 0.0), total


def _throughput_level(
    server: LoopbackProcess, concurrency: int, waves: int, latency: float, patched: str | None
) -> bool | None:
    n = waves * concurrency
    server_proc = psutil.Process(server.pid)
    server.reset()
    scpu0, (busy0, _) = sum(server_proc.cpu_times()[:2]), _busy_cores()
    seconds, cpu = asyncio.run(_burst(server.url, concurrency, n, patched))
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
        f"{achieved:7.2f} req/s = {frac:6.1%} of ideal {ideal:.1f} {target}"
    )
    print(
        f"    client CPU {cpu / n * 1e3:5.2f} ms/request ({cpu / seconds:5.1%} of one core; one free core "
        f"would cap it at {n / cpu:6.1f} req/s); server CPU {scpu / seconds:5.1%} of one core; other "
        f"processes {others:4.2f} of {psutil.cpu_count()} cores; server: {st.get('requests')} answered, "
        f"{st.get('images', '?')} images, {st.get('connections', '?')} connections accepted, "
        f"at most {st.get('max_in_flight')} in flight"
    )
    return verdict


def _profile_level(
    server: LoopbackProcess, concurrency: int, waves: int, patched: str | None, top: int = 30
) -> None:
    n = waves * concurrency
    prof = cProfile.Profile()
    prof.enable()
    seconds, _ = asyncio.run(_burst(server.url, concurrency, n, patched))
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

    def __init__(self, cfg: VLMConfig, total: int, on_mark: Any, patched: str | None = None) -> None:
        self.cfg, self.total, self.on_mark, self.patched = cfg, total, on_mark, patched
        self.client: VLMClient | None = None
        self.done = self.requests = 0
        self.marks = {int(total * q / 4): q * 25 for q in range(1, 5)}

    def provenance(self) -> dict[str, Any]:
        return {"scorer": self.name, "version": self.version, "model": self.cfg.model}

    async def ascore(self, traj: Trajectory) -> EpisodeScore:
        if self.client is None:  # made on the batch's event loop
            self.client = _make_client(self.cfg, self.patched)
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


def _memory_child(url: str, episodes: int, concurrency: int, patched: str | None, out: Any) -> None:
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
    scorer = SyntheticScorer(
        cfg, episodes, lambda pct: marks.__setitem__(pct, proc.memory_info().rss), patched
    )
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


def _memory(url: str, episodes: int, concurrency: int, latency: float, patched: str | None) -> bool:
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_memory_child, args=(url, episodes, concurrency, patched, q))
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
    ap.add_argument("--profile", type=int, default=None, help="only cProfile the client at this concurrency")
    ap.add_argument(
        "--patched-client",
        choices=("httpx", "aiohttp"),
        default=None,
        help="MONKEYPATCH the client as recommended, on this transport (bench only; see patch_client); "
        "the figures are then NOT those of the shipped ars/vlm/client.py",
    )
    args = ap.parse_args()
    levels = [int(x) for x in args.levels.split(",") if x]

    with LoopbackProcess(args.latency, kind=args.server) as server:
        print(
            f"server: loopback TEST DOUBLE (not a model), {args.server} kind, in its own process "
            f"(pid {server.pid}); simulated model latency {args.latency:g} s per request; "
            f"one 256x256 PNG per request; {psutil.cpu_count()} CPUs"
        )
        if args.patched_client:
            print(
                f"client: MONKEYPATCHED as recommended ({args.patched_client} transport; bench only), "
                "NOT the shipped ars/vlm/client.py"
            )
        else:
            print("client: ars.vlm.client.VLMClient as shipped")
        if args.profile is not None:
            _profile_level(server, args.profile, args.waves, args.patched_client)
            return
        verdicts = [
            _throughput_level(server, c, args.waves, args.latency, args.patched_client) for c in levels
        ]
        flat = None
        if args.episodes:
            flat = _memory(
                server.url, args.episodes, args.episode_concurrency, args.latency, args.patched_client
            )
    checks = [v for v in verdicts if v is not None] + ([flat] if flat is not None else [])
    waves_ok = args.waves >= 20
    print(
        f"verdict: {sum(checks)}/{len(checks)} targets met"
        + ("" if waves_ok else f" (only {args.waves} waves: the targets ask for >= 20)")
        + f"; command: .venv/bin/python bench/bench_vlm_batch.py {' '.join(sys.argv[1:])}".rstrip()
    )


if __name__ == "__main__":
    main()
