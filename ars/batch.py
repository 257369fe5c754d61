"""Score many episodes with one scorer: cached per episode, resumable, with a progress bar.

A crash or Ctrl-C loses at most the episode in flight; the next run reads every finished episode from
the cache. Data problems (:class:`TrajectoryError`) stop the run with the episode named; any other error
inside the scorer marks that episode failed (recorded, cached, retried with ``retry_failed``).
"""

from __future__ import annotations

from collections.abc import Callable

from tqdm.auto import tqdm

from ars.score_cache import ScoreCache
from ars.scorers.base import EpisodeScore, Scorer
from ars.trajectory import EpisodeKey, Trajectory, TrajectoryError


def score_episodes(
    keys: list[EpisodeKey],
    open_episode: Callable[[EpisodeKey], Trajectory],
    scorer: Scorer,
    cache: ScoreCache,
    retry_failed: bool = False,
    progress: bool = True,
) -> dict[EpisodeKey, EpisodeScore]:
    """Scores for ``keys`` (global episode index order preserved)."""
    out: dict[EpisodeKey, EpisodeScore] = {}
    hits = 0
    bar = tqdm(keys, desc=f"scoring ({scorer.name})", unit="ep", disable=not progress)
    for key in bar:
        traj = open_episode(key)
        cached = cache.get(traj)
        if cached is not None and (cached.status == "ok" or not retry_failed):
            out[key] = cached
            hits += 1
            bar.set_postfix(cached=hits)
            continue
        try:
            score = scorer.score(traj)
        except TrajectoryError:
            raise
        except Exception as e:  # noqa: BLE001 - a scorer failure is recorded, not fatal
            score = EpisodeScore.failed(key.index, f"{type(e).__name__}: {e}", scorer.provenance())
        _check(score, traj)
        cache.put(traj, score)
        out[key] = score
    return out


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
