"""Progress scorers and their registry. ``make_scorer(name, **params)`` fails with the known names.

Scorers fill one slot (``Scorer.score(trajectory) -> EpisodeScore``): ``ars`` (the agents of
``ars.agent`` against a VLM), ``privileged`` (simulator-state progress, ``app:privileged-progress``),
``gvl``, ``topreward``, ``external`` (another reward model's curves from a file) and ``distilled`` (the
progress model of ``ars.distill``). The VLM baselines'
prompts, the task-hints files they share with ARS, and the simulator oracle (a scripted TEST DOUBLE of a
VLM, for offline runs) live here too. May import ``ars.common``, ``ars.data``, ``ars.metrics``,
``ars.vlm``, ``ars.harness``, ``ars.agent`` and ``ars.distill``.
"""

from __future__ import annotations

from typing import Any

from ars.common.errors import ArsError
from ars.common.registry import Registry, UnknownName
from ars.scorers.base import Scorer
from ars.scorers.privileged import PrivilegedScorer


class UnknownScorer(UnknownName):
    """A ``curation.scorer.name`` no scorer is registered under; the message lists the known ones."""


class ScorerParamsError(ArsError, ValueError):
    """Bad ``curation.scorer.params``; the message names the scorer and what it accepts."""


# Tag "vlm": the scorer queries the endpoint of the top-level ``vlm`` group (its client is imported on
# first use: it pulls in openai).
SCORERS: Registry[Any] = Registry("scorer", "curation.scorer.name", error=UnknownScorer)
SCORERS.register("privileged", PrivilegedScorer)  # simulator-state progress (app:privileged-progress)
SCORERS.register("ars", lazy="ars.scorers.ars:ArsScorer", tags=("vlm",))
SCORERS.register("gvl", lazy="ars.scorers.gvl:GvlScorer", tags=("vlm",))  # GVL-style single prompt
SCORERS.register("topreward", lazy="ars.scorers.topreward:TopRewardScorer", tags=("vlm",))  # log P("True")
# curves of other reward models from a file (app:output-normalization)
SCORERS.register("external", lazy="ars.scorers.external:ExternalScorer")
# Tag "frames": reads the camera without a VLM. A progress model trained by python -m ars.distill.
SCORERS.register("distilled", lazy="ars.scorers.distilled:DistilledScorer", tags=("frames",))


def vlm_scorers() -> tuple[str, ...]:
    """The scorers that query the top-level ``vlm`` endpoint (the registry's ``vlm`` tag)."""
    return SCORERS.names(tag="vlm")


def frame_scorers() -> tuple[str, ...]:
    """The scorers that read the camera: the VLM scorers and those tagged ``frames``."""
    return (*vlm_scorers(), *SCORERS.names(tag="frames"))


def make_scorer(name: str, **params: Any) -> Scorer:
    """The scorer registered as ``name``, built with ``params`` (``curation.scorer.params``)."""
    factory = SCORERS.get(name)
    try:
        return factory(**params)
    except (TypeError, ValueError) as e:
        raise ScorerParamsError(f"curation.scorer.params for scorer {name!r}: {e}") from None


__all__ = [
    "SCORERS",
    "Scorer",
    "ScorerParamsError",
    "UnknownScorer",
    "frame_scorers",
    "make_scorer",
    "vlm_scorers",
]
