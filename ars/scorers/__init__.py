"""Progress scorers and their registry. ``make_scorer(name, **params)`` fails with the known names."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ars.scorers.base import EpisodeScore, Scorer
from ars.scorers.privileged import PrivilegedScorer


def _ars(**params: Any) -> Scorer:
    from ars.scorers.ars import ArsScorer

    return ArsScorer(**params)


def _gvl(**params: Any) -> Scorer:
    from ars.scorers.gvl import GvlScorer

    return GvlScorer(**params)


def _topreward(**params: Any) -> Scorer:
    from ars.scorers.topreward import TopRewardScorer

    return TopRewardScorer(**params)


def _external(**params: Any) -> Scorer:
    from ars.scorers.external import ExternalScorer

    return ExternalScorer(**params)


# VLM-backed scorers are imported on first use (the client pulls in openai).
SCORERS: dict[str, Callable[..., Scorer]] = {
    "privileged": PrivilegedScorer,
    "ars": _ars,
    "gvl": _gvl,  # GVL-style single prompt (app:gvl-single-prompt)
    "topreward": _topreward,  # log P("True") per video prefix
    "external": _external,  # curves of other reward models from a file (app:output-normalization)
}


class UnknownScorer(KeyError):
    def __str__(self) -> str:
        return str(self.args[0])


class ScorerParamsError(ValueError):
    """Bad ``curation.scorer.params``; the message names the scorer and what it accepts."""


def make_scorer(name: str, **params: Any) -> Scorer:
    if name not in SCORERS:
        raise UnknownScorer(f"unknown scorer {name!r}; known scorers: {', '.join(sorted(SCORERS))}")
    try:
        return SCORERS[name](**params)
    except (TypeError, ValueError) as e:
        raise ScorerParamsError(f"curation.scorer.params for scorer {name!r}: {e}") from None


__all__ = ["SCORERS", "EpisodeScore", "Scorer", "ScorerParamsError", "UnknownScorer", "make_scorer"]
