"""The ARS scorer: the agentic workflow on one trajectory against a VLM endpoint, or the labelled
``sim_oracle`` test double offline. ``score`` retries a failed run up to ``max_attempts`` times and then
returns a failed score with the reason (never a silent score).

Params (``curation.scorer.params``): ``workflow`` (full | single_context | no_verification |
no_inspection_no_verification), ``use_outcome`` (condition on terminal outcome labels: ``ars_outcome``),
``references`` (a references file: ``ars_ref``), ``candidate_scorer`` (audit another scorer's curve:
``ars_audit``), ``hints`` (a task-hints file), ``harness`` and ``loop`` (settings), ``max_attempts``.
The ``vlm`` dict is the top-level ``vlm`` config group.
"""

from __future__ import annotations

import asyncio
from dataclasses import asdict
from typing import Any

from ars.agent import prompts
from ars.agent.loop import LoopSettings, run_session
from ars.agent.references import load_references, reference_media
from ars.agent.session import open_session
from ars.data.candidate_table import CandidateTable
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory
from ars.harness.settings import HarnessSettings
from ars.harness.tools import TOOLS
from ars.harness.workflows import get_workflow
from ars.scorers.params import digest
from ars.scorers.task_hints import load_hints
from ars.scorers.vlm_scorer import VlmScorer

ORACLE = "sim_oracle"


class ArsScorer(VlmScorer):
    name = "ars"
    version = "1"

    def __init__(
        self,
        vlm: dict | None = None,
        workflow: str = "full",
        use_outcome: bool = False,
        references: str | None = None,
        candidate_scorer: str | None = None,
        candidate_params: dict | None = None,
        candidate_file: str | None = None,
        hints: str | None = None,
        harness: dict | None = None,
        loop: dict | None = None,
        max_attempts: int = 2,
    ) -> None:
        if not vlm or not vlm.get("name"):
            raise ValueError(
                "ARS needs a VLM: add vlm=qwen36_27b_vllm (a vLLM server), vlm=openai_compatible, or "
                "vlm=sim_oracle (an offline scripted test double, not a model)"
            )
        get_workflow(workflow)
        if max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {max_attempts}")
        self.vlm = dict(vlm)
        self.workflow = workflow
        self.use_outcome = bool(use_outcome)
        self.harness = HarnessSettings(**(harness or {}))
        self.loop = LoopSettings(**(loop or {}))
        self.max_attempts = int(max_attempts)
        self.references_path = references
        self.references = load_references(references) if references else []
        self.hints_path = hints
        self.hints = load_hints(hints) if hints else {}
        if candidate_scorer and candidate_file:
            raise ValueError("give candidate_scorer or candidate_file, not both")
        self.candidate_scorer = None
        if candidate_scorer:
            from ars.scorers import make_scorer

            self.candidate_scorer = make_scorer(candidate_scorer, **(candidate_params or {}))
        self.candidate_table = CandidateTable(candidate_file) if candidate_file else None
        self.endpoints = None  # the shared endpoint clients; None for the oracle
        if self.vlm["name"] != ORACLE:
            from ars.scorers.vlm_endpoint import Endpoints

            self.endpoints = Endpoints(self.vlm, "ARS")

    def provenance(self) -> dict[str, Any]:
        vlm = (
            {"name": ORACLE, "model": "sim_oracle (scripted test double, not a VLM)"}
            if self.endpoints is None
            else self.endpoints.provenance()
        )
        return {
            "scorer": self.name,
            "version": self.version,
            "prompt_version": prompts.PROMPT_VERSION,
            "workflow": self.workflow,
            "vlm": vlm,
            "use_outcome": self.use_outcome,
            "references": digest(self.references),
            "hints": digest(self.hints),
            "candidate": (
                self.candidate_scorer.provenance()
                if self.candidate_scorer
                else self.candidate_table.provenance()
                if self.candidate_table
                else None
            ),
            "tools": digest(TOOLS),
            "harness": asdict(self.harness),
            "loop": asdict(self.loop),
        }

    def input_digest(self, trajectory: Trajectory) -> str | None:
        """What this episode's score depends on beyond the provenance and the recorded data: the digest of
        its candidate curve when the candidates come from a file (None otherwise: the score cache keys
        on the provenance alone)."""
        return self.candidate_table.episode_digest(trajectory) if self.candidate_table else None

    def _client(self, trajectory: Trajectory, shared: bool) -> Any:
        """The oracle is per trajectory (closed when the episode ends); a real endpoint's client is the
        base's (see :class:`VlmScorer`)."""
        if self.endpoints is None:
            from ars.scorers.sim_oracle import SimOracleClient

            return SimOracleClient(trajectory)
        return super()._client(trajectory, shared)

    async def _candidate(self, trajectory: Trajectory) -> list | None:
        if self.candidate_table is not None:
            return self.candidate_table.curve(trajectory)
        if self.candidate_scorer is None:
            return None
        c = await asyncio.to_thread(self.candidate_scorer.score, trajectory)  # keep the batch's loop free
        if c.status != "ok" or not c.frames:
            raise RuntimeError(f"the candidate scorer {self.candidate_scorer.name!r} failed: {c.error}")
        return list(zip(c.frames, c.progress, strict=True))

    async def _run(self, trajectory: Trajectory, shared: bool = False) -> EpisodeScore:
        """Up to ``max_attempts`` runs; usage sums over all of them. Endpoint failures (unreachable, 4xx,
        budget spent) end the attempts and are marked ``extra.infrastructure`` so batch reruns retry the
        episode without counting it against ``curation.max_runs``."""
        from ars.agent.loop import UsageTap
        from ars.vlm.errors import BudgetExceeded, VLMError

        candidate = await self._candidate(trajectory)
        outcome = trajectory.outcome if self.use_outcome else None
        async with self._client_for(trajectory, shared) as client:
            tap = UsageTap(client)
            last: EpisodeScore | None = None
            for attempt in range(1, self.max_attempts + 1):
                session = open_session(
                    trajectory,
                    self.workflow,
                    outcome=outcome,
                    references=self.references,
                    candidate=candidate,
                    hints=self.hints.get(trajectory.instruction, ""),
                    settings=self.harness,
                    reference_loader=reference_media,
                )
                try:
                    last = await run_session(session, tap, self.loop)
                except VLMError as e:
                    last = EpisodeScore.failed(trajectory.key.index, f"{type(e).__name__}: {e}", {})
                    last.trace, last.extra = session.trace, {"infrastructure": True}
                    if isinstance(e, BudgetExceeded) or not _transient(e):
                        break
                    continue
                finally:
                    if last is not None:
                        last.usage = tap.usage()
                last.extra["attempts"] = attempt
                if last.status == "ok":
                    break
            assert last is not None
            last.extra.setdefault("attempts", attempt)
            if last.status != "ok":
                last.error = f"failed after {last.extra['attempts']} attempt(s): {last.error}"
            last.provenance = self.provenance()
            return last


def _transient(e: Exception) -> bool:
    """Worth another attempt now: an unreachable or overloaded endpoint (not a rejected request)."""
    from ars.vlm.errors import VLMUnavailable

    return isinstance(e, VLMUnavailable)
