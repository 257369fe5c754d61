"""Review priority of scored episodes, most in need of a person first. Pure.

Order: the episodes a cascade sent to its teacher because the progress model was least sure (most
uncertain first), failed scoring, ``needs_review``, low confidence, outcome-inconsistent curves (a
success whose progress ends low, a failure whose progress reaches the top), disagreement between two
scorers (when compared), then the rest, and last the episodes without a curve (unscored demos); within
a class, the worst first (lowest confidence, largest inconsistency or disagreement), then episode
index. Points are 0..1000.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

LOW_CONFIDENCE = 2  # an edit or event at this confidence (1..5) or below
SUCCESS_ENDS_BELOW = 500  # a success whose final progress is below this is inconsistent
FAILURE_REACHES = 950  # a failure whose progress reaches this is inconsistent
DISAGREEMENT = 150  # mean absolute difference in points between two scorers' curves

CLASSES = (
    "cascade",
    "failed",
    "needs review",
    "low confidence",
    "inconsistent",
    "disagreement",
    "other",
    "not scored",
)


@dataclass(frozen=True)
class Priority:
    rank: int  # index into CLASSES
    severity: float  # within a class, larger first
    reason: str

    @property
    def label(self) -> str:
        return CLASSES[self.rank]


def disagreement(a: Iterable[int], b: Iterable[int]) -> float:
    """Mean absolute difference of two dense curves in points (equal lengths)."""
    return float(np.mean(np.abs(np.asarray(list(a), float) - np.asarray(list(b), float))))


def priority(v: object) -> Priority:
    """The review class of an ``EpisodeView`` (``run_data``) and why."""
    u = getattr(v, "cascade_uncertainty", None)
    if u is not None:
        return Priority(0, float(u), f"the cascade's progress model was least sure (uncertainty {u:.3f})")
    if v.status == "failed":
        return Priority(1, 0.0, f"scoring failed: {v.error or 'no reason recorded'}")
    if v.status != "ok" or v.points is None:
        return Priority(7, 0.0, "a demo, kept whole" if v.source == "demo" else "no curve")
    if v.needs_review:
        return Priority(2, 0.0, "the scorer asked for review")
    if v.min_confidence is not None and v.min_confidence <= LOW_CONFIDENCE:
        return Priority(3, float(LOW_CONFIDENCE - v.min_confidence), f"confidence {v.min_confidence} of 5")
    final, peak = v.points[-1], max(v.points)
    if v.outcome is True and final < SUCCESS_ENDS_BELOW:
        return Priority(4, float(SUCCESS_ENDS_BELOW - final), f"a success whose progress ends at {final}")
    if v.outcome is False and peak >= FAILURE_REACHES:
        return Priority(4, float(peak - FAILURE_REACHES), f"a failure whose progress reaches {peak}")
    if v.second is not None:
        d = disagreement(v.points, v.second)
        if d >= DISAGREEMENT:
            return Priority(5, d, f"scorers differ by {d:.0f} points on average")
    return Priority(6, 0.0, "")


def ordered(views: Iterable[object]) -> list[tuple[object, Priority]]:
    """``views`` with their priority, most in need of review first."""
    pairs = [(v, priority(v)) for v in views]
    return sorted(pairs, key=lambda p: (p[1].rank, -p[1].severity, p[0].index))
