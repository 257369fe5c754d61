"""``curation.executor=ray``: the episodes left to score sharded over Ray actors.

Each actor (``ray.scoring.actors`` of them, each asking for ``ray.scoring.num_cpus`` / ``num_gpus``) builds
the catalog and the scorer once from the run's config and runs the same asyncio batch as the local
executor (``ars.scoring.batch``) on its shard, with its share of ``curation.concurrency`` and of the
endpoints' ``vlm.concurrency``, writing each episode's score file into the same cache itself. The driver
only tracks completion and reads the finished scores back from the cache, so local and Ray runs resume each
other's work; the data and ``paths.cache_dir`` must therefore be at the same path on every node (a shared
filesystem).

Fault tolerance is Ray's: an actor that dies (its process or node lost) is restarted up to
``ray.max_restarts`` times and its shard's call is retried; the retry skips what the cache already holds
and takes over the shard's own leases at once (the lease owner is the shard, not the process). The
endpoints' circuit breakers are shared by all actors (``ars.scoring.ray_health``).
"""

from __future__ import annotations

import logging
import uuid
from dataclasses import replace
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from ars.common.progress import progress_bar
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import EpisodeKey, Trajectory, TrajectoryError
from ars.scoring.curate_inputs import CurateInputs
from ars.scoring.errors import ScoringError, ScoringStopped

log = logging.getLogger(__name__)
POLL_S = 2.0


def shares(total: int, n: int) -> list[int]:
    """``total`` split into ``n`` near-equal integer shares, each at least 1."""
    return [max(1, total // n + (i < total % n)) for i in range(n)]


def run_parts(cfg: CurateInputs) -> dict[str, Any]:
    """The resolved parts of the run config an actor needs (plain data, picklable)."""
    parts = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in ("dataset", "curation", "paths")}
    parts["vlm"] = OmegaConf.to_container(cfg.vlm, resolve=True) if cfg.get("vlm") else None
    parts["seed"], parts["progress_bars"] = int(cfg.seed), False
    return parts


class ScoringActor:
    """One Ray scoring worker (the executor wraps it with ``ray.remote``): catalog, scorer and cache built
    once; ``score`` runs the asyncio batch on a shard of episode keys."""

    def __init__(
        self, parts: dict, concurrency: int, vlm_concurrency: int | None, board: str | None, owner: str
    ) -> None:
        import ray

        from ars.scorers import make_scorer
        from ars.scoring.ray_health import SharedHealth
        from ars.scoring.run_config import batch_settings, open_catalog, scorer_params
        from ars.scoring.score_cache import ScoreCache

        cfg = OmegaConf.create(parts)
        if vlm_concurrency is not None and cfg.vlm is not None:
            cfg.vlm.concurrency = vlm_concurrency
        self.catalog = open_catalog(cfg)
        self.scorer = make_scorer(cfg.curation.scorer.name, **scorer_params(cfg))
        endpoints = getattr(self.scorer, "endpoints", None)
        if endpoints is not None and board is not None:
            endpoints.use_health(SharedHealth(ray.get_actor(board)))
        self.cache = ScoreCache.of(Path(cfg.paths.cache_dir), self.scorer)
        self.settings = replace(batch_settings(cfg, concurrency), progress=False, lease_owner=owner)
        self.settled = 0

    async def cache_key(self) -> str:
        return self.cache.key

    async def settled_count(self) -> int:
        return self.settled

    async def score(self, keys: list[EpisodeKey]) -> dict[str, Any]:
        """Score the shard; ``{"stopped": why | None, "settled": n}``. Data errors raise."""
        from ars.scoring.batch import ascore_episodes

        self.settled = 0
        trajs = {k: self.catalog.open(k) for k in keys}

        def tick(_: EpisodeScore) -> None:
            self.settled += 1

        try:
            await ascore_episodes(keys, trajs, self.scorer, self.cache, self.settings, on_done=tick)
        except ScoringStopped as e:
            return {"stopped": e.why, "settled": self.settled}
        return {"stopped": None, "settled": self.settled}


def score_on_ray(
    cfg: CurateInputs,
    keys: list[EpisodeKey],
    left: list[EpisodeKey],
    trajs: dict[EpisodeKey, Trajectory],
    scorer: Any,
    cache: Any,
) -> dict[EpisodeKey, EpisodeScore]:
    """Scores for ``keys`` (index order), those in ``left`` (not final in the cache: the caller has just
    read it) scored on Ray actors; raises
    ``ScoringStopped`` when every endpoint went out of rotation, ``TrajectoryError`` for bad data."""
    from ars.common.ray_cluster import connect, fitting_actors
    from ars.scoring.ray_health import HealthBoard

    ray = connect(cfg.ray)
    sc = cfg.ray.scoring
    n = fitting_actors(ray, "scoring", min(sc.actors, len(left)), sc.num_cpus, sc.num_gpus)
    endpoints = getattr(scorer, "endpoints", None)
    run = uuid.uuid4().hex[:8]
    board, board_name = None, None
    if endpoints is not None:  # named, so actors look it up instead of holding a handle argument
        board_name = f"ars-endpoint-health-{run}"
        board = (
            ray.remote(HealthBoard)
            .options(name=board_name, max_restarts=-1)
            .remote(endpoints.config.breaker_failures)
        )
    vlm_total = int(cfg.vlm.concurrency) if cfg.get("vlm") and "concurrency" in cfg.vlm else None
    per_vlm = shares(vlm_total, n) if vlm_total else [None] * n
    per_batch = shares(int(cfg.curation.concurrency), n)
    retries = int(cfg.ray.max_restarts)
    actor_cls = ray.remote(ScoringActor).options(
        num_cpus=cfg.ray.scoring.num_cpus,
        num_gpus=cfg.ray.scoring.num_gpus,
        max_restarts=retries,
        max_task_retries=retries,
    )
    parts = run_parts(cfg)
    actors = [
        actor_cls.remote(parts, per_batch[i], per_vlm[i], board_name, f"ray:{run}:shard{i}") for i in range(n)
    ]
    try:
        keys_ok = ray.get([a.cache_key.remote() for a in actors])
        if any(k != cache.key for k in keys_ok):
            raise ScoringError(
                f"the Ray actors' scorer settings differ from the driver's (cache keys {keys_ok} vs "
                f"{cache.key}): install the same version of the project on every node"
            )
        log.info(
            "scoring %d episodes on %d Ray actors (%d already in the cache)",
            len(left),
            n,
            len(keys) - len(left),
        )
        calls = [a.score.remote(left[i::n]) for i, a in enumerate(actors)]
        results = _wait(ray, calls, actors, len(keys), len(keys) - len(left), scorer.name, cfg.progress_bars)
    finally:
        for a in actors:
            ray.kill(a)
        if board is not None:
            ray.kill(board)
    out = {k: s for k in keys if (s := cache.get(trajs[k])) is not None}
    stopped = [r["stopped"] for r in results if r["stopped"]]
    if stopped:
        ok = sum(v.status == "ok" for v in out.values())
        raise ScoringStopped(stopped[0], ok, len(out) - ok, len(keys) - len(out))
    missing = [k for k in keys if k not in out]
    if missing:
        raise ScoringError(f"{len(missing)} episode(s) have no score after the Ray run (first: {missing[0]})")
    return out


def _wait(ray: Any, calls: list, actors: list, total: int, initial: int, name: str, bars: bool) -> list[dict]:
    """Results of the shards' calls, with a progress bar fed by the actors' counts; data errors and
    actors lost beyond their restarts are re-raised as the project's named errors."""
    bar = progress_bar(
        total=total, initial=initial, desc=f"scoring ({name}, Ray)", unit="ep", disable=not bars
    )
    shown = initial
    pending = list(calls)
    try:
        while pending:
            _, pending = ray.wait(pending, num_returns=len(pending), timeout=POLL_S)
            try:
                now = initial + sum(ray.get([a.settled_count.remote() for a in actors], timeout=POLL_S))
            except (ray.exceptions.GetTimeoutError, ray.exceptions.RayError):
                continue  # an actor is restarting; its count comes back with it
            if now > shown:
                bar.update(now - shown)
                shown = now
        try:
            return ray.get(calls)
        except ray.exceptions.RayTaskError as e:
            if isinstance(e.cause, TrajectoryError):
                raise e.cause from None
            raise
        except ray.exceptions.RayActorError as e:
            raise ScoringError(
                f"a Ray scoring actor was lost more than ray.max_restarts times ({e}); finished episodes are "
                "in the score cache: rerun the same command to go on"
            ) from None
    finally:
        bar.close()
