"""Score many episodes with one scorer: cached per episode, resumable, concurrent, safe across workers.

- One result file per episode (``ScoreCache``, written atomically): a crash or Ctrl-C loses at most the
  episodes in flight, and a rerun reads every finished one.
- Failed episodes are recorded with a run count; a rerun retries them while ``runs < max_runs`` (or
  always with ``retry_failed``), so a flaky endpoint does not leave holes and a hopeless episode is not
  retried forever.
- ``concurrency`` episodes are in flight at once (scorers with ``async ascore``; others run in threads).
- Several processes or machines may score one dataset: per-episode leases (``ars.scoring.leases``) make each
  episode scored once; a worker that finishes waits for episodes leased by others and takes over the
  leases of dead workers.

Data problems (:class:`TrajectoryError`) stop the run with the episode named; any other error inside
the scorer marks that episode failed.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from ars.common.progress import progress_bar
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import EpisodeKey, Trajectory, TrajectoryError
from ars.scorers.base import Scorer
from ars.scoring.leases import Leases
from ars.scoring.score_cache import ScoreCache


def _runs(score: EpisodeScore) -> int:
    return int((score.extra or {}).get("runs", 1))


def _final(score: EpisodeScore, retry_failed: bool, max_runs: int) -> bool:
    """A cached score that is not run again: ok, or failed with its runs used up (unless retry_failed)."""
    return score.status == "ok" or (not retry_failed and _runs(score) >= max_runs)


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
) -> dict[EpisodeKey, EpisodeScore]:
    """Scores for ``keys`` (global episode index order preserved)."""
    if concurrency < 1 or max_runs < 1:
        raise ValueError(f"concurrency and max_runs must be >= 1, got {concurrency}, {max_runs}")
    return asyncio.run(
        _score_all(
            keys,
            open_episode,
            scorer,
            cache,
            retry_failed,
            progress,
            concurrency,
            max_runs,
            lease_ttl_s,
            poll_s,
        )
    )


async def _score_all(
    keys, open_episode, scorer, cache, retry_failed, progress, concurrency, max_runs, ttl, poll
):
    out: dict[EpisodeKey, EpisodeScore] = {}
    trajs = {k: open_episode(k) for k in keys}
    previous: dict[EpisodeKey, EpisodeScore] = {}
    todo: list[EpisodeKey] = []
    for k in keys:
        cached = cache.get(trajs[k])
        if cached is not None and _final(cached, retry_failed, max_runs):
            out[k] = cached
        else:
            todo.append(k)
            if cached is not None:
                previous[k] = cached
    leases = Leases(cache.dir / "leases", ttl_s=ttl)
    bar = progress_bar(
        total=len(keys),
        initial=len(out),
        desc=f"scoring ({scorer.name})",
        unit="ep",
        disable=not progress,
    )
    counts = {"cached": len(out), "failed": 0, "elsewhere": 0}
    sem = asyncio.Semaphore(concurrency)
    deferred: list[EpisodeKey] = []

    async def heartbeat() -> None:
        while True:
            await asyncio.sleep(max(1.0, ttl / 4))
            leases.renew()

    async def one(k: EpisodeKey) -> None:
        traj = trajs[k]
        async with sem:
            if not leases.acquire(k.dataset, k.local_index):
                deferred.append(k)
                counts["elsewhere"] += 1
                bar.set_postfix(counts, refresh=False)
                return
            try:
                done = cache.get(traj)  # another worker may have finished it just before we took the lease
                if done is not None and _final(done, retry_failed, max_runs):
                    out[k] = done
                else:
                    out[k] = await _score_one(scorer, traj, cache, done or previous.get(k))
                    counts["failed"] += out[k].status != "ok"
            finally:
                leases.release(k.dataset, k.local_index)
        bar.set_postfix(counts, refresh=False)  # shown with the next paced refresh
        bar.update(1)

    beat = asyncio.create_task(heartbeat())
    try:
        await asyncio.gather(*(one(k) for k in todo))
        while deferred:  # episodes other workers hold: wait for their results or their leases to expire
            await asyncio.sleep(poll)
            waiting = list(deferred)
            deferred.clear()
            for k in waiting:
                busy = leases.held_by_other(k.dataset, k.local_index)
                done = cache.get(trajs[k])
                if busy:
                    deferred.append(k)
                elif done is not None:  # the other worker finished (and released its lease)
                    out[k] = done
                    bar.update(1)
                else:  # its worker died: take the episode over
                    counts["elsewhere"] -= 1
                    await one(k)
    finally:
        beat.cancel()
        bar.close()
        closer = getattr(scorer, "aclose", None)
        if closer is not None:
            await closer()
    return {k: out[k] for k in keys}


async def _score_one(scorer: Scorer, traj: Trajectory, cache: ScoreCache, previous: EpisodeScore | None):
    try:
        if hasattr(scorer, "ascore"):
            score = await scorer.ascore(traj)
        else:
            score = await asyncio.to_thread(scorer.score, traj)
    except TrajectoryError:
        raise
    except Exception as e:  # noqa: BLE001 - a scorer failure is recorded, not fatal
        score = EpisodeScore.failed(traj.key.index, f"{type(e).__name__}: {e}", scorer.provenance())
    _check(score, traj)
    before = _runs(previous) if previous else 0
    # an endpoint failure (unreachable, budget spent) is not the episode's fault: it does not use up a run
    counted = 0 if (score.extra or {}).get("infrastructure") else 1
    score.extra = {**(score.extra or {}), "runs": before + counted}
    cache.put(traj, score)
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
