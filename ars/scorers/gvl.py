"""GVL-style single-prompt baseline (`app:gvl-single-prompt`): the instruction and the episode's frames
in one request, the first frame as the 0% reference; the model answers one completion percentage per
other frame in a single reply.

Params (``curation.scorer.params``): ``vlm`` (the top-level ``vlm`` group; the presets pass it with
``${vlm}``), ``order`` (``shuffled``: the reference first, the other frames permuted with a seed per
episode, GVL's protocol; ``chronological``: time order), ``seed``, ``max_frames`` (null: every frame,
the paper's protocol; N: N evenly spaced frames including the first and last), ``hints`` (the task-hints
file ARS uses), ``max_attempts`` (requests per episode while the reply cannot be parsed).

Native prediction frames are the frames shown, in time order: progress = percent / 100 (floats; no
``points``, since a model may answer 33.5% for one episode and whole numbers for the next, and a run's
progress table must not mix integer and float episodes). The answered percentages are kept in
``extra.percent``. Endpoint failures are marked ``extra.infrastructure`` (batch reruns retry them without
counting a run), as for ARS.
"""

from __future__ import annotations

import asyncio
from typing import Any

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory
from ars.harness.evidence import sample_frames
from ars.scorers import baseline_prompts as bp
from ars.scorers import gvl_prompt as gp
from ars.scorers.params import check_int, digest
from ars.scorers.task_hints import load_hints
from ars.scorers.vlm_endpoint import Endpoints, encode_frames
from ars.scorers.vlm_scorer import VlmScorer
from ars.vlm.errors import VLMError
from ars.vlm.usage import add_reply_usage

AGENT = "gvl"
REPLY_CHARS = 20_000  # the reply text kept in the score (data for debugging, never executed)


class GvlScorer(VlmScorer):
    name = "gvl"
    version = "1"

    def __init__(
        self,
        vlm: dict | None = None,
        order: str = "shuffled",
        seed: int = 0,
        max_frames: int | None = None,
        hints: str | None = None,
        max_attempts: int = 2,
    ) -> None:
        if order not in gp.ORDERS:
            raise ValueError(f"order={order!r} is unknown; use one of: {', '.join(gp.ORDERS)}")
        check_int("seed", seed, -(2**63))
        if max_frames is not None:
            check_int("max_frames", max_frames, 2, extra="(the reference and one more) or null (every frame)")
        check_int("max_attempts", max_attempts, 1)
        self.endpoints = Endpoints(vlm, "gvl")
        self.order, self.seed, self.max_frames, self.max_attempts = order, seed, max_frames, max_attempts
        self.hints = load_hints(hints) if hints else {}

    def provenance(self) -> dict[str, Any]:
        return {
            "scorer": self.name,
            "version": self.version,
            "prompt_version": bp.GVL_VERSION,
            "vlm": self.endpoints.provenance(),
            "order": self.order,
            "seed": self.seed,
            "max_frames": self.max_frames,
            "hints": digest(self.hints),
        }

    def shown_frames(self, trajectory: Trajectory) -> list[int]:
        """The frames put in the prompt, ascending (original indices; 0 and T always included)."""
        n = trajectory.n_frames if self.max_frames is None else self.max_frames
        return sample_frames(0, trajectory.last_frame, n)

    def presentation(self, trajectory: Trajectory) -> list[int]:
        """The shown frames in prompt order (label k is ``result[k - 1]``)."""
        k = trajectory.key
        seed = gp.episode_seed(self.seed, k.dataset, k.local_index)
        return gp.presentation(self.shown_frames(trajectory), self.order, seed)

    async def _run(self, trajectory: Trajectory, shared: bool) -> EpisodeScore:
        index = trajectory.key.index
        shown = self.presentation(trajectory)
        if len(shown) < 2:  # a one-frame episode: the reference alone, nothing to ask
            return EpisodeScore(index, [0], [0.0], provenance=self.provenance(), extra={"percent": [0.0]})
        usage: dict[str, dict[str, int]] = {}
        async with self._client_for(trajectory, shared) as client:
            parts = await asyncio.to_thread(encode_frames, trajectory, sorted(shown), client)
            images = [parts[f] for f in shown]  # presentation order
            hints = self.hints.get(trajectory.instruction, "")
            msgs = gp.messages(trajectory.instruction, hints, self.order, images)
            error, text = "", ""
            for attempt in range(1, self.max_attempts + 1):
                try:
                    reply = await client.chat(msgs, None, AGENT)
                except VLMError as e:
                    why = f"{type(e).__name__}: {e}"
                    return self._failed(index, why, usage, {"infrastructure": True, "attempts": attempt})
                add_reply_usage(usage, AGENT, reply.usage)
                text = reply.text
                try:
                    percents = gp.parse_percentages(text, len(shown))
                except gp.GvlParseError as e:
                    cut = reply.finish_reason == "length"
                    error = str(e) + (" (the reply was cut off at vlm.max_tokens)" if cut else "")
                    continue
                return self._score(index, shown, percents, text, usage, attempt)
            why = f"unparseable reply after {self.max_attempts} attempt(s): {error}"
            extra = {"attempts": self.max_attempts, "reply": text[:REPLY_CHARS]}
            return self._failed(index, why, usage, extra)

    def _score(
        self, index: int, shown: list[int], percents: dict[int, float], text: str, usage: dict, attempts: int
    ) -> EpisodeScore:
        frames, pct = gp.to_time_order(shown, percents)
        return EpisodeScore(
            index,
            frames,
            [p / 100.0 for p in pct],
            usage=usage,
            provenance=self.provenance(),
            extra={"percent": pct, "presentation": shown, "attempts": attempts, "reply": text[:REPLY_CHARS]},
        )
