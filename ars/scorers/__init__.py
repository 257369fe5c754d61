"""Progress scorers and their registry. ``make_scorer(name, **params)`` fails with the known names.

Scorers fill one slot (``Scorer.score(trajectory) -> EpisodeScore``): ``ars`` (the agents of
``ars.agent`` against a VLM), ``privileged`` (simulator-state progress, ``app:privileged-progress``),
``gvl``, ``topreward`` and ``external`` (another reward model's curves from a file). The VLM baselines'
prompts, the task-hints files they share with ARS, and the simulator oracle (a scripted TEST DOUBLE of a
VLM, for offline runs) live here too. May import ``ars.common``, ``ars.data``, ``ars.metrics``,
``ars.vlm``, ``ars.harness`` and ``ars.agent``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ars.scorers.base import Scorer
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


__all__ = ["SCORERS", "Scorer", "ScorerParamsError", "UnknownScorer", "make_scorer"]
