"""Which episodes a cascade sends to its teacher scorer. Pure.

The progress model scored every episode and gave each an uncertainty (the mean over its frames of the
ensemble's spread). The model's labelled episodes (those it was trained on) take the teacher's curves;
among the others, the least sure go to the teacher: those whose uncertainty exceeds ``threshold`` (all
of them when it is None), most uncertain first (ties: lower episode index first), at most
``floor(teacher_share * n_scored)`` of them. Episode indices are global.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass

from ars.common.errors import ArsError


class CascadeSettingsError(ArsError, ValueError):
    """``curation.cascade`` values outside their range; the message names the key and the range."""


@dataclass(frozen=True)
class Routing:
    """Where each scored episode's curve comes from.

    Attributes:
        labelled: episodes the model was trained on (teacher's curves), ascending.
        routed: episodes sent to the teacher for their uncertainty, most uncertain first.
        model: episodes that keep the model's curve, ascending.
        cap: the most episodes ``routed`` may hold.
    """

    labelled: tuple[int, ...]
    routed: tuple[int, ...]
    model: tuple[int, ...]
    cap: int

    @property
    def teacher(self) -> tuple[int, ...]:
        """Every episode the teacher scores, ascending."""
        return tuple(sorted((*self.labelled, *self.routed)))


def check_settings(teacher_share: float, threshold: float | None) -> None:
    """Raise :class:`CascadeSettingsError` unless ``teacher_share`` is in (0, 1] and ``threshold`` >= 0."""
    if not (isinstance(teacher_share, int | float) and 0.0 < float(teacher_share) <= 1.0):
        raise CascadeSettingsError(
            f"curation.cascade.teacher_share must be in (0, 1] (the most episodes sent to the teacher, as a "
            f"share of those scored), got {teacher_share!r}"
        )
    if threshold is not None and not (isinstance(threshold, int | float) and float(threshold) >= 0.0):
        raise CascadeSettingsError(
            f"curation.cascade.threshold must be >= 0 (an uncertainty: the ensemble's spread, 0..0.5) "
            f"or null (the least sure first, up to teacher_share), got {threshold!r}"
        )


def route(
    uncertainty: Mapping[int, float],
    labelled: Collection[int],
    teacher_share: float,
    threshold: float | None,
    n_scored: int,
) -> Routing:
    """Split the episodes of ``uncertainty`` (episode -> mean uncertainty >= 0) between model and teacher.

    ``labelled`` episodes absent from ``uncertainty`` are ignored; ``n_scored`` (the episodes the cascade
    scores, including any the model failed on) sets the cap.
    """
    check_settings(teacher_share, threshold)
    cap = int(math.floor(float(teacher_share) * n_scored + 1e-9))
    known = set(uncertainty)
    kept_labelled = sorted(known & set(labelled))
    candidates = [
        e for e in known - set(kept_labelled) if threshold is None or uncertainty[e] > float(threshold)
    ]
    candidates.sort(key=lambda e: (-uncertainty[e], e))
    routed = tuple(candidates[:cap])
    model = tuple(sorted(known - set(kept_labelled) - set(routed)))
    return Routing(tuple(kept_labelled), routed, model, cap)
