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

from ars.curation.corrections import SCALE, as_points, curve_in_force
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
    return {
        k
        for k, t in trajs.items()
        if curve_in_force(decisions.get((k.dataset, k.local_index)), t.fingerprint, None)[0] == "exclude"
    }


def overlay(decisions: Mapping[tuple[str, int], Any], trajs: Mapping[Any, Any], scores: Mapping) -> Overlay:
    """Apply ``decisions`` (``ReviewStore.current()``) to ``scores`` of the episodes ``trajs``."""
    out = Overlay(dict(scores))
    for k, t in trajs.items():
        d = decisions.get((k.dataset, k.local_index))
        s = scores.get(k)
        base = dense_points(s, t.last_frame) if s is not None and s.status == "ok" else None
        kind, pts = curve_in_force(d, t.fingerprint, base)
        if kind == "none":
            continue
        out.counts[kind] += 1
        if kind == "exclude":
            out.excluded.add(k)
            out.scores.pop(k, None)
        elif kind == "correct":
            out.scores[k] = replace(
                s,
                frames=list(range(t.n_frames)),
                progress=[int(v) / SCALE for v in pts],
                points=[int(v) for v in pts],
                scale=SCALE,
                extra={**s.extra, "review": {"decision": d.id, "reviewer": d.reviewer}},
            )
    return out
