"""Score many episodes with one scorer: cached per episode, resumable, concurrent, safe across workers.

- One result file per episode (``ScoreCache``, written atomically): a crash or Ctrl-C loses at most the
  episodes in flight, and a rerun reads every finished one.
- Failed episodes are recorded with run counts; a rerun retries them while ``runs < max_runs`` (or
  always with ``retry_failed``), so a flaky endpoint does not leave holes and a hopeless episode is not
  retried forever. Endpoint failures (``extra.infrastructure``) are not the episode's fault: they count
  ``infra_runs`` instead, and after ``max_infra_runs`` of them the episode is failed for good, with why.
- ``concurrency`` episodes are in flight at once (scorers with ``async ascore``; others run in threads).
- Several processes or machines may score one dataset: per-episode leases (``ars.scoring.leases``) make each
  episode scored once. An episode another live worker holds waits, without taking a slot, for that
  worker's result or for its lease to go stale (its process died on this host: at once; another host:
  after ``lease_ttl_s``), then is taken over and scored like the rest, concurrently.
- A scorer backed by VLM endpoints (``scorer.endpoints``, :mod:`ars.scorers.vlm_endpoint`) shares one
  circuit breaker over them; when every endpoint is out of rotation the batch stops with
  :class:`ScoringStopped` (finished episodes kept) instead of failing the rest one by one.

Data problems (:class:`TrajectoryError`) stop the run with the episode named; any other error inside
the scorer marks that episode failed.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ars.common.hold import hold_point
from ars.common.progress import progress_bar
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import EpisodeKey, Trajectory, TrajectoryError
from ars.scorers.base import Scorer
from ars.scoring.errors import ScoringStopped
from ars.scoring.leases import Leases
from ars.scoring.score_cache import ScoreCache
from ars.vlm.errors import VLMUnavailable


@dataclass(frozen=True)
class BatchSettings:
    """How a batch runs (``curation.*`` keys of the same names). Times in seconds."""

    retry_failed: bool = False
    concurrency: int = 1
    max_runs: int = 1
    max_infra_runs: int = 5
    lease_ttl_s: float = 600.0
    poll_s: float = 2.0
    progress: bool = True
    lease_owner: str | None = None  # who holds this batch's leases; None: this process (host:pid:nonce)

    def __post_init__(self) -> None:
        for name in ("concurrency", "max_runs", "max_infra_runs"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        for name in ("lease_ttl_s", "poll_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")


def runs_of(score: EpisodeScore) -> tuple[int, int]:
    """(runs, infra_runs) recorded on a cached score: runs that count against ``max_runs``, and runs
    that failed on the endpoint."""
    extra = score.extra or {}
    return int(extra.get("runs", 1)), int(extra.get("infra_runs", 0))


def is_final(score: EpisodeScore, s: BatchSettings) -> bool:
    """A cached score that is not run again: ok, or failed with its runs used up (unless retry_failed)."""
    if score.status == "ok":
        return True
    runs, infra = runs_of(score)
    return not s.retry_failed and (runs >= s.max_runs or infra >= s.max_infra_runs)


def score_episodes(
    keys: list[EpisodeKey],
    open_episode: Callable[[EpisodeKey], Trajectory],
    scorer: Scorer,
    cache: ScoreCache,
    retry_failed: bool = False,
    progress: bool = True,
    concurrency: int = 1,
    max_runs: int = 1,
    lease_ttl_s: float = 600.0,
    poll_s: float = 2.0,
    max_infra_runs: int = 5,
) -> dict[EpisodeKey, EpisodeScore]:
    """Scores for ``keys`` (global episode index order preserved), in this process."""
    s = BatchSettings(retry_failed, concurrency, max_runs, max_infra_runs, lease_ttl_s, poll_s, progress)
    trajs = {k: open_episode(k) for k in keys}
    return asyncio.run(ascore_episodes(keys, trajs, scorer, cache, s))


async def ascore_episodes(
    keys: list[EpisodeKey],
    trajs: dict[EpisodeKey, Trajectory],
    scorer: Scorer,
    cache: ScoreCache,
    s: BatchSettings,
    on_done: Callable[[EpisodeScore], Any] | None = None,
) -> dict[EpisodeKey, EpisodeScore]:
    """The batch on the running event loop (a Ray actor calls it directly). ``on_done`` is called with
    every episode's score as it is settled (cached ones included). Closes the scorer's clients at the end."""
    try:
        return await _Batch(keys, trajs, scorer, cache, s, on_done).run()
    finally:
        closer = getattr(scorer, "aclose", None)
        if closer is not None:
            await closer()


class _Batch:
    def __init__(self, keys, trajs, scorer, cache, s: BatchSettings, on_done) -> None:
        self.keys, self.trajs, self.scorer, self.cache, self.s = keys, trajs, scorer, cache, s
        self.on_done = on_done
        self.out: dict[EpisodeKey, EpisodeScore] = {}
        self.leases = Leases(cache.dir / "leases", ttl_s=s.lease_ttl_s, owner=s.lease_owner)
        self.sem = asyncio.Semaphore(s.concurrency)
        self.counts = {"cached": 0, "failed": 0, "elsewhere": 0}
        self.previous: dict[EpisodeKey, EpisodeScore] = {}
        self.stopped: str | None = None
        self.bar: Any = None

    async def run(self) -> dict[EpisodeKey, EpisodeScore]:
        todo: list[EpisodeKey] = []
        for k in self.keys:
            cached = self.cache.get(self.trajs[k])
            if cached is not None and is_final(cached, self.s):
                self._settle(k, cached, count=False)
                self.counts["cached"] += 1
            else:
                todo.append(k)
                if cached is not None:
                    self.previous[k] = cached
        self.bar = progress_bar(
            total=len(self.keys),
            initial=len(self.out),
            desc=f"scoring ({self.scorer.name})",
            unit="ep",
            disable=not self.s.progress,
        )
        beat = asyncio.create_task(self._heartbeat())
        tasks = [asyncio.create_task(self._one(k)) for k in todo]
        try:
            if tasks:
                done, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_EXCEPTION)
                for t in pending:
                    t.cancel()
                await asyncio.gather(*pending, return_exceptions=True)
                for t in done:
                    if not t.cancelled() and t.exception() is not None:
                        raise t.exception()
        finally:
            beat.cancel()
            self.bar.close()
            self.leases.sweep()
        if self.stopped is not None:
            ok = sum(v.status == "ok" for v in self.out.values())
            raise ScoringStopped(self.stopped, ok, len(self.out) - ok, len(self.keys) - len(self.out))
        return {k: self.out[k] for k in self.keys}

    def _settle(self, k: EpisodeKey, score: EpisodeScore, count: bool = True) -> None:
        self.out[k] = score
        if self.on_done is not None:
            self.on_done(score)
        if count:
            self.bar.set_postfix(self.counts, refresh=False)  # shown with the next paced refresh
            self.bar.update(1)

    async def _heartbeat(self) -> None:
        while True:
            await asyncio.sleep(max(1.0, self.s.lease_ttl_s / 4))
            self.leases.renew()

    def _outage(self) -> str | None:
        """Why no endpoint is left, or None (scorers without endpoints never stop the batch)."""
        endpoints = getattr(self.scorer, "endpoints", None)
        check = getattr(endpoints, "unavailable", None)
        return check() if check is not None else None

    async def _one(self, k: EpisodeKey) -> None:
        traj = self.trajs[k]
        previous = self.previous.get(k)
        stamp = self.cache.stamp(traj)
        waited = False
        while True:
            async with self.sem:
                if self.stopped is None:
                    self.stopped = self._outage()
                if self.stopped is not None:
                    return
                done = self.cache.get(traj)
                if done is not None and (
                    is_final(done, self.s) or (waited and self.cache.stamp(traj) != stamp)
                ):
                    self._settle(k, done)  # finished by another worker meanwhile
                    return
                if self.leases.acquire(k.dataset, k.local_index):
                    if waited:
                        self.counts["elsewhere"] -= 1
                    try:
                        score = await _score_one(self.scorer, traj, self.cache, done or previous, self.s)
                    finally:
                        self.leases.release(k.dataset, k.local_index)
                    self.counts["failed"] += score.status != "ok"
                    self._settle(k, score)
                    return
            if not waited:  # another live worker holds it: wait outside the slots, check again
                waited = True
                self.counts["elsewhere"] += 1
                self.bar.set_postfix(self.counts, refresh=False)
            await asyncio.sleep(self.s.poll_s)


async def _score_one(
    scorer: Scorer, traj: Trajectory, cache: ScoreCache, previous: EpisodeScore | None, s: BatchSettings
) -> EpisodeScore:
    try:
        if hasattr(scorer, "ascore"):
            score = await scorer.ascore(traj)
        else:
            score = await asyncio.to_thread(scorer.score, traj)
    except TrajectoryError:
        raise
    except VLMUnavailable as e:  # e.g. its endpoint went out of rotation before the scorer started
        score = EpisodeScore.failed(traj.key.index, f"{type(e).__name__}: {e}", scorer.provenance())
        score.extra = {"infrastructure": True}
    except Exception as e:  # noqa: BLE001 - a scorer failure is recorded, not fatal
        score = EpisodeScore.failed(traj.key.index, f"{type(e).__name__}: {e}", scorer.provenance())
    _check(score, traj)
    runs, infra = runs_of(previous) if previous else (0, 0)
    # an endpoint failure (unreachable, budget spent) is not the episode's fault: it does not use up a run
    if (score.extra or {}).get("infrastructure"):
        infra += 1
        if infra >= s.max_infra_runs:
            score.error = (
                f"{score.error} [the endpoint failed this episode in {infra} runs: given up "
                f"(curation.max_infra_runs={s.max_infra_runs}; curation.retry_failed=true tries it again)]"
            )
    else:
        runs += 1
    score.extra = {**(score.extra or {}), "runs": runs, "infra_runs": infra}
    cache.put(traj, score)
    hold_point("scoring.episode_written")
    return score


def _check(score: EpisodeScore, traj: Trajectory) -> None:
    """A scorer's output must cover frame 0 and the last frame, in order, with values in [0, 1]."""
    if score.status != "ok":
        return
    f = score.frames
    problem = None
    if not f or f[0] != 0 or f[-1] != traj.last_frame:
        problem = f"native frames must start at 0 and end at {traj.last_frame}"
    elif any(b <= a for a, b in zip(f, f[1:], strict=False)):
        problem = "native frames must be strictly increasing"
    elif len(score.progress) != len(f) or any(not (0.0 <= p <= 1.0) for p in score.progress):
        problem = "progress must have one value in [0, 1] per native frame"
    if problem:
        score.status, score.error = "failed", f"invalid scorer output: {problem}"
