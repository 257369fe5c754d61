"""TOPReward baseline: progress from the log-probability of "True" to "is the task complete after these
frames?", asked for every prefix of the video (one query per native frame). How the log-prob is read
and its limits are in :mod:`ars.scorers.topreward_plan`.

Params (``curation.scorer.params``): ``vlm`` (the top-level ``vlm`` group, passed by the presets with
``${vlm}``; ``vlm.thinking`` must not be true), ``normalization`` (``linear``: (max(raw, -30) + 30) / 30,
the primary convention; ``prob``: exp(raw)), ``top_logprobs`` (k alternatives per token, 1..20),
``prefix_stride`` (score every s-th frame and the last; 1 = every frame, the paper's protocol),
``max_frames`` (frames shown per prefix; null = all of them, the paper's protocol), ``hints``.

The score's ``progress`` uses the chosen convention; ``extra`` keeps the raw log-probs and both
conventions, so the other one needs no new queries (``ars.metrics.normalization`` applies either).
Endpoint failures end the episode at the first one (the other queries are cancelled) and are marked
``extra.infrastructure``, as for ARS.
"""

from __future__ import annotations

import asyncio
import math
from typing import Any

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory
from ars.metrics.normalization import TOPREWARD_FLOOR
from ars.scorers import baseline_prompts as bp
from ars.scorers import topreward_plan as tp
from ars.scorers.params import check_int, digest
from ars.scorers.task_hints import load_hints
from ars.scorers.vlm_endpoint import Endpoints, encode_frames
from ars.scorers.vlm_scorer import VlmScorer
from ars.vlm.errors import VLMError
from ars.vlm.usage import add_reply_usage

AGENT = "topreward"
TEMPERATURE = 0.0


class TopRewardScorer(VlmScorer):
    name = "topreward"
    version = "1"

    def __init__(
        self,
        vlm: dict | None = None,
        normalization: str = "linear",
        top_logprobs: int = 20,
        prefix_stride: int = 1,
        max_frames: int | None = None,
        hints: str | None = None,
    ) -> None:
        if normalization not in tp.NORMALIZATIONS:
            raise ValueError(
                f"normalization={normalization!r} is unknown; use one of: {', '.join(tp.NORMALIZATIONS)}"
            )
        check_int("top_logprobs", top_logprobs, 1, 20, "(the OpenAI API allows at most 20)")
        check_int("prefix_stride", prefix_stride, 1)
        if max_frames is not None:
            check_int("max_frames", max_frames, 1, extra="or null (every frame of the prefix)")
        self.endpoints = Endpoints(vlm, "topreward")
        if self.endpoints.config.thinking is True:
            raise ValueError(
                "topreward reads the log-prob of the first answer token, and vlm.thinking=true makes the "
                "model think first: set vlm.thinking=false (or null for an instruct model such as "
                "Qwen3-VL-Instruct)"
            )
        self.normalization, self.top_logprobs = normalization, top_logprobs
        self.prefix_stride, self.max_frames = prefix_stride, max_frames
        self.hints = load_hints(hints) if hints else {}

    def provenance(self) -> dict[str, Any]:
        return {
            "scorer": self.name,
            "version": self.version,
            "prompt_version": bp.TOPREWARD_VERSION,
            "vlm": self.endpoints.provenance(),
            "normalization": self.normalization,
            "request": {"max_tokens": 1, "temperature": TEMPERATURE, "top_logprobs": self.top_logprobs},
            "answer": tp.ANSWER,
            "floor": TOPREWARD_FLOOR,
            "prefix_stride": self.prefix_stride,
            "max_frames": self.max_frames,
            "hints": digest(self.hints),
        }

    def plan(self, trajectory: Trajectory) -> list[tp.Prefix]:
        return tp.plan_prefixes(trajectory.last_frame, self.prefix_stride, self.max_frames)

    async def _run(self, trajectory: Trajectory, shared: bool) -> EpisodeScore:
        plan = self.plan(trajectory)
        hints = self.hints.get(trajectory.instruction, "")
        usage: dict[str, dict[str, int]] = {}
        async with self._client_for(trajectory, shared) as client:
            # at most the endpoint's in-flight cap is built and reserved against the token budget at once
            gate = asyncio.Semaphore(client.cfg.concurrency)

            async def one(prefix: tp.Prefix) -> tp.TrueLogprob:
                async with gate:
                    msgs = tp.messages(trajectory.instruction, hints, [parts[f] for f in prefix.shown])
                    request = {"max_tokens": 1, "top_logprobs": self.top_logprobs, "temperature": TEMPERATURE}
                    reply = await client.chat(msgs, None, AGENT, **request)
                add_reply_usage(usage, AGENT, reply.usage)
                return tp.true_logprob(tp.first_token(reply.logprobs, reply.reasoning))

            needed = sorted({f for p in plan for f in p.shown})
            parts = await asyncio.to_thread(encode_frames, trajectory, needed, client)
            try:  # the first failure cancels the queries still waiting
                async with asyncio.TaskGroup() as group:
                    tasks = [group.create_task(one(p)) for p in plan]
            except BaseExceptionGroup as eg:
                e = eg.exceptions[0]
                if not isinstance(e, VLMError | tp.LogprobsMissing | tp.AnswerNotFirst):
                    raise e from None
                extra = {"infrastructure": True} if isinstance(e, VLMError) else {}
                return self._failed(trajectory.key.index, f"{type(e).__name__}: {e}", usage, extra)
        return self._score(trajectory.key.index, plan, [t.result() for t in tasks], usage)

    def _score(
        self, index: int, plan: list[tp.Prefix], found: list[tp.TrueLogprob], usage: dict
    ) -> EpisodeScore:
        raw = [f.raw for f in found]
        linear, clipped = tp.to_progress(raw, "linear")
        prob, _ = tp.to_progress(raw, "prob")
        chosen = linear if self.normalization == "linear" else prob
        frames = [p.end for p in plan]
        unlisted = {
            str(t): (f.bound if f.bound is not None and math.isfinite(f.bound) else None)
            for t, f in zip(frames, found, strict=True)
            if not f.listed
        }
        return EpisodeScore(
            index,
            frames,
            [float(x) for x in chosen],
            usage=usage,
            provenance=self.provenance(),
            extra={
                "normalization": self.normalization,
                "raw_logprob": raw,
                "progress_linear": [float(x) for x in linear],
                "progress_prob": [float(x) for x in prob],
                "clipped": clipped,
                "true_not_listed": unlisted,  # {frame: smallest listed log-prob}; raw there is the floor
                "frames_shown": [len(p.shown) for p in plan],
            },
        )
