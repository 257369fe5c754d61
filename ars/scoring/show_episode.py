"""Views of an already scored episode, read back from the score cache (nothing is scored here).

``python -m ars.show_episode`` is the command line over :func:`show_episode`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ars.common.config import ConfigError
from ars.common.errors import ArsError


class NotScored(ArsError, ValueError):
    """The episode has no usable score under these settings; the message says what to run."""


def show_episode(cfg: Any, episode: int, out: Path) -> tuple[Path, Path]:
    """Write ``ep<N>.png`` (progress curve, frame insets, event intervals) and ``ep<N>.rrd`` (a Rerun
    recording) of global episode ``episode`` under ``out``; returns both paths. ``cfg`` is a validated
    run config with the settings that scored it. Raises ConfigError for an episode outside the datasets
    and NotScored when the cache has no successful score for it."""
    from ars.reports.episode_views import rerun_recording, timeline_png
    from ars.scorers import make_scorer
    from ars.scoring.run_config import open_catalog, scorer_params
    from ars.scoring.score_cache import ScoreCache

    scorer = make_scorer(cfg.curation.scorer.name, **scorer_params(cfg))
    catalog = open_catalog(cfg)
    by_index = {k.index: k for k in catalog.keys()}
    if episode not in by_index:
        raise ConfigError(f"episode={episode} is not in the configured datasets (0..{max(by_index)})")
    traj = catalog.open(by_index[episode])
    score = ScoreCache.of(Path(cfg.paths.cache_dir), scorer).get(traj)
    if score is None or score.status != "ok":
        why = "not scored with these settings" if score is None else f"its scoring failed: {score.error}"
        raise NotScored(f"episode {episode} is {why}; score it first (python -m ars.score ...)")
    return (
        timeline_png(score, traj, out / f"ep{episode:05d}.png"),
        rerun_recording(score, traj, out / f"ep{episode:05d}.rrd"),
    )
