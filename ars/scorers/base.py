"""The scorer role: ``Scorer.score(trajectory) -> EpisodeScore``.

Progress crosses this boundary as floats in [0, 1] at the scorer's native frames; integer-valued scorers
(ARS: points 0..1000) also return ``points`` and their ``scale``; the result type lives in
:mod:`ars.data.episode_score`.
"""

from __future__ import annotations

from typing import Any, Protocol

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory


class Scorer(Protocol):
    """Estimates per-frame progress of a trajectory."""

    name: str
    version: str

    def provenance(self) -> dict[str, Any]:
        """Everything that determines the output besides the trajectory (the cache key)."""
        ...

    def score(self, trajectory: Trajectory) -> EpisodeScore: ...
