"""Reviewers' decisions laid over cached scores for a curation (``curation.review=<store>``). Pure.

Nothing is rescored: an ``exclude`` drops the episode from the curation (no chunk of it is a candidate
or kept), a ``correct`` replaces the scorer's curve with the corrected one (points 0..1000 at every
frame; progress is points / 1000), an ``accept`` keeps the scorer's curve. A decision made on other
recorded data than the episode has now (its fingerprint differs) is stale: it is ignored and counted.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ars.curation.corrections import SCALE, apply_segments, as_points, segments_from_dicts
from ars.data.curve import densify
from ars.data.episode_score import EpisodeScore


@dataclass
class Overlay:
    scores: dict  # EpisodeKey -> EpisodeScore, corrections applied
    excluded: set = field(default_factory=set)  # EpisodeKeys dropped from the curation
    counts: dict = field(default_factory=lambda: {"accept": 0, "exclude": 0, "correct": 0, "stale": 0})


def dense_points(score: EpisodeScore, last_frame: int) -> np.ndarray:
    """The scorer's curve in points at every frame 0..T (int64)."""
    frames = np.asarray(score.frames, dtype=np.int64)
    if score.points is not None and score.scale == SCALE:
        pts = densify(frames, np.asarray(score.points), last_frame, integer=True)
        if pts is not None:
            return pts
    return as_points(densify(frames, np.asarray(score.progress, dtype=np.float64), last_frame))


def excluded(decisions: Mapping[tuple[str, int], Any], trajs: Mapping[Any, Any]) -> set:
    """The episodes of ``trajs`` whose decision in force excludes them (not stale): left out before
    scoring, so no model time is spent on them."""
    out = set()
    for k, t in trajs.items():
        d = decisions.get((k.dataset, k.local_index))
        if d is not None and d.kind == "exclude" and d.fingerprint == t.fingerprint:
            out.add(k)
    return out


def overlay(decisions: Mapping[tuple[str, int], Any], trajs: Mapping[Any, Any], scores: Mapping) -> Overlay:
    """Apply ``decisions`` (``ReviewStore.current()``) to ``scores`` of the episodes ``trajs``."""
    out = Overlay(dict(scores))
    for k, t in trajs.items():
        d = decisions.get((k.dataset, k.local_index))
        if d is None:
            continue
        if d.fingerprint != t.fingerprint:
            out.counts["stale"] += 1
            continue
        if d.kind == "exclude":
            out.excluded.add(k)
            out.scores.pop(k, None)
        elif d.kind == "correct":
            s = scores.get(k)
            if s is None or s.status != "ok":
                out.counts["stale"] += 1  # nothing to correct any more (the scorer's curve is gone)
                continue
            pts = apply_segments(dense_points(s, t.last_frame), segments_from_dicts(d.segments))
            out.scores[k] = replace(
                s,
                frames=list(range(t.n_frames)),
                progress=[int(v) / SCALE for v in pts],
                points=[int(v) for v in pts],
                scale=SCALE,
                extra={**s.extra, "review": {"decision": d.id, "reviewer": d.reviewer}},
            )
        out.counts[d.kind] += 1
    return out
