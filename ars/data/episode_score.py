"""The result every scorer returns: one episode's progress at the scorer's native frames.

Progress crosses package boundaries as floats in [0, 1] at native frames (original frame indices);
integer-valued scorers (ARS: points 0..1000) also carry ``points`` and their ``scale``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np


@dataclass
class EpisodeScore:
    """Progress of one episode at native frames.

    Attributes:
        episode_index: global episode index.
        frames: native frame indices (original), strictly increasing, from 0 to T.
        progress: floats in [0, 1], one per native frame.
        points: integers in [0, scale] (or None).
        scale: what points are out of (1000 for ARS).
        status: "ok" or "failed" (failed episodes are left out of curation and counted).
        error: why it failed.
        events, summary, usage: what the scorer recorded (ARS: timeline, summary, tokens).
        provenance: what produced it (scorer, version, settings, dataset fingerprint).
        trace: ARS tool calls in order (evidence ids, never image bytes).
        extra: scorer-specific details (ARS: progress edits, needs_review).
    """

    episode_index: int
    frames: list[int]
    progress: list[float]
    points: list[int] | None = None
    scale: int | None = None
    status: str = "ok"
    error: str | None = None
    events: list[dict] = field(default_factory=list)
    summary: str = ""
    usage: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    trace: list[dict] = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EpisodeScore:
        return cls(**d)

    @classmethod
    def failed(cls, episode_index: int, error: str, provenance: dict) -> EpisodeScore:
        return cls(episode_index, [], [], status="failed", error=error, provenance=provenance)

    @classmethod
    def dense(cls, episode_index: int, progress: np.ndarray, provenance: dict, **kw: Any) -> EpisodeScore:
        p = np.asarray(progress, dtype=np.float64)
        return cls(episode_index, list(range(p.size)), [float(x) for x in p], provenance=provenance, **kw)
