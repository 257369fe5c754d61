"""Where and how the configured episodes are scored: the quick endpoint check, then the batch scorer in
this process (``curation.executor=local``) or on Ray actors (``curation.executor=ray``).

The one place that chooses the executor, so ``run_config`` (settings) and ``ray_executor`` (the actors)
each import only downward and never each other.
"""

from __future__ import annotations

from typing import Any

from ars.scoring.curate_inputs import CurateInputs
from ars.scoring.run_config import batch_settings


def score_configured(cfg: CurateInputs, keys: list, open_episode: Any, scorer: Any, cache: Any) -> dict:
    """Score ``keys`` as ``cfg.curation`` says: the quick endpoint check first (when anything is left to
    score and ``curation.endpoint_check=quick``), then ``ars.scoring.batch`` in this process or, with
    ``curation.executor=ray``, on Ray actors (``ars.scoring.ray_executor``). The curate stage and the
    benchmarks share it. Raises ``EndpointCheckFailed`` / ``ScoringStopped`` (``ars.scoring.errors``)."""
    from ars.scoring.batch import ascore_episodes, is_final

    settings = batch_settings(cfg)
    trajs = {k: open_episode(k) for k in keys}
    left = [k for k in keys if (c := cache.get(trajs[k])) is None or not is_final(c, settings)]
    if left and cfg.curation.endpoint_check == "quick":
        check_endpoints(scorer)
    if cfg.curation.executor == "ray" and left:
        from ars.scoring.ray_executor import score_on_ray

        return score_on_ray(cfg, keys, left, trajs, scorer, cache)
    import asyncio

    return asyncio.run(ascore_episodes(keys, trajs, scorer, cache, settings))


def check_endpoints(scorer: Any) -> None:
    """The quick check (``ars.vlm.preflight.quick_checks``) of every endpoint of ``scorer`` (none for
    scorers without ``endpoints``), at once; raises ``EndpointCheckFailed`` naming each failure and fix."""
    import asyncio

    from ars.scoring.errors import EndpointCheckFailed
    from ars.vlm.preflight import quick_checks

    endpoints = getattr(scorer, "endpoints", None)
    if endpoints is None:
        return
    key = repr(endpoints.configs)
    if key in _CHECKED:  # train.py checks before its data step; the curate stage need not ask again
        return
    checks = asyncio.run(quick_checks(endpoints.configs))
    problems = [f"{c.detail}" + (f" -> {c.fix}" if c.fix else "") for c in checks if c.status == "FAIL"]
    if problems:
        raise EndpointCheckFailed(problems)
    _CHECKED.add(key)


_CHECKED: set[str] = set()  # endpoint settings that passed the quick check in this process
