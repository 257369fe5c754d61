"""ARS-Learn's progress estimation and chunk curation: the lowest of the project's packages.

Layers: ``ars.common`` (utilities every package may import) < the rest of ``ars`` < ``policy`` <
``sim_eval``; ``real_robot`` uses only ``ars.common``; ``train.py`` sits on top. Nothing in ``ars``
imports ``policy``, ``sim_eval`` or ``real_robot``. Inside ``ars`` the subpackages form ranks,
``common`` < ``data``, ``metrics``, ``vlm`` < ``harness``, ``curation`` < ``agent``, ``distill`` <
``scorers`` < ``reports`` < ``scoring``: a subpackage imports itself and lower ranks only, never a
sibling of its own rank (``tests/test_layers.py`` checks every import):

- ``common``: config schemas and composing (and the ``STAGES`` registry), the error family (``ArsError``),
  the registry style, stage inputs, CLI arguments, atomic writes, progress-bar pacing.
- ``data``: trajectories, progress curves, episode scores, progress and candidate tables, and LeRobot
  dataset access (``data.lerobot_io``; with ``distill``, the only parts of ``ars`` that import lerobot).
- ``metrics``: reward-quality metrics (pure). ``vlm``: the OpenAI-compatible client, the only code that
  talks to the network, and the endpoint preflight.
- ``harness``: the ARS harness (timeline, evidence, checks, progress state, tools; pure).
- ``curation``: selection rules over progress curves (pure) and ``python -m ars.curation``.
- ``agent``: the ARS agents: a session over the harness, the tool-calling loop, prompts, media
  retention, references. ``distill``: the small causal progress model (a LeRobot reward model,
  ``ars_progress``, on torch) and its online stepper.
- ``scorers``: the scorer role and its registry (ARS, privileged, GVL, TOPReward, external curves, the
  simulator-oracle test double). ``reports``: plots, timeline views, usage tables, the run report.
- ``scoring``: batch scoring (leases, score cache), the curate stage and the run-config checks of the
  dataset and curation.

The modules left at the top are command lines (``python -m ars.score``, ``ars.preflight``,
``ars.show_episode``) that only parse and call.

For scripts, the names below are the stable public API (imported on first use, so ``import ars`` is
cheap and loads neither torch nor lerobot)::

    from ars import open_session, Trajectory, make_scorer, RuleConfig, select
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    # data
    "Trajectory": "ars.data.trajectory",
    "TrajectoryError": "ars.data.trajectory",
    "EpisodeKey": "ars.data.trajectory",
    "Curve": "ars.data.curve",
    "densify": "ars.data.curve",
    "EpisodeScore": "ars.data.episode_score",
    "DatasetSpec": "ars.data.lerobot_io",
    "OutcomeSpec": "ars.data.lerobot_io",
    "EpisodeCatalog": "ars.data.lerobot_io",
    # the ARS agent
    "open_session": "ars.agent.session",
    "Session": "ars.agent.session",
    "run_session": "ars.agent.loop",
    # scorers
    "SCORERS": "ars.scorers",
    "Scorer": "ars.scorers",
    "make_scorer": "ars.scorers",
    "UnknownScorer": "ars.scorers",
    "ScorerParamsError": "ars.scorers",
    # selection rules
    "RULES": "ars.curation.rule_config",
    "RuleConfig": "ars.curation.rule_config",
    "RuleError": "ars.curation.rule_config",
    "Selection": "ars.curation.rules",
    "select": "ars.curation.rules",
    # the VLM endpoint
    "VLMConfig": "ars.vlm.config",
    "VLMClient": "ars.vlm.client",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'ars' has no attribute {name!r}; public names: {', '.join(__all__)}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip __getattr__
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
