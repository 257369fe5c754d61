"""Pure parts of the TOPReward baseline (`app:compared-methods`, `app:output-normalization`): which
prefixes are queried, the prompt of one prefix, reading log P("True") from a reply's top log-probs, and
the two output conventions.

Method. For every native frame t the model sees the instruction and the frames 0..t (time order) and is
asked whether the task is complete at the last frame, answering True or False. We request one completion
token (``max_tokens=1``) with ``logprobs=true, top_logprobs=k`` and read the natural-log probability of
the answer token "True" from the alternatives listed for that first token (the standard OpenAI fields;
no server-specific prompt-logprobs). Tokens whose text is "True" once surrounding whitespace is removed
count as "True"; when several are listed (e.g. "True" and " True") their probabilities are summed.

Limits. (1) Only the top k alternatives are visible: when "True" is not among them its log-prob is below
the smallest listed one, and we use the fixed floor -30, the lower clip of the linear convention (linear
progress 0, probability exp(-30) ≈ 9e-14); the smallest listed log-prob is kept as ``bound``. (2) The
first generated token must be the answer: a thinking block (``vlm.thinking=true``) comes first, so the
scorer refuses that setting and fails an episode whose reply opens with reasoning. (3) Log-probs are
the server's numbers; the request sends ``temperature=0`` so servers that report log-probs after
temperature scaling report the unscaled distribution.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ars.common.errors import ArsError
from ars.harness.evidence import sample_frames
from ars.metrics.normalization import TOPREWARD_FLOOR, normalize
from ars.scorers import baseline_prompts as bp
from ars.vlm.reply import TokenLogprob

ANSWER = "True"
NORMALIZATIONS = {"linear": "topreward_linear", "prob": "topreward_prob"}  # name -> ars.metrics convention


class LogprobsMissing(ArsError, ValueError):
    """A reply without the log-probs the method reads; the message says what the server must support."""


@dataclass(frozen=True)
class Prefix:
    """One query: ``end`` is the native frame it scores, ``shown`` the original frames in the prompt
    (ascending, ``shown[-1] == end``)."""

    end: int
    shown: tuple[int, ...]


def plan_prefixes(last_frame: int, stride: int = 1, max_frames: int | None = None) -> list[Prefix]:
    """The prefixes of an episode with frames 0..``last_frame``.

    Args:
        stride: score every ``stride``-th frame (0, s, 2s, ...); the last frame is always scored.
            1 (the paper's protocol) scores every frame.
        max_frames: frames shown per prefix, evenly spaced over 0..end with both ends included;
            None shows every frame of the prefix (the paper's protocol).
    """
    if last_frame < 0 or stride < 1 or (max_frames is not None and max_frames < 1):
        raise ValueError(
            f"need last_frame >= 0, stride >= 1, max_frames >= 1 or None; got {last_frame}, "
            f"{stride}, {max_frames}"
        )
    ends = sorted({*range(0, last_frame + 1, stride), last_frame})
    return [
        Prefix(t, tuple(range(t + 1)) if max_frames is None else tuple(sample_frames(0, t, max_frames)))
        for t in ends
    ]


def messages(instruction: str, hints: str, image_parts: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One prefix's request: the task text, the frames in time order, the question. The text before the
    frames is the same for every prefix, so a server with prefix caching reuses consecutive prompts."""
    if not image_parts:
        raise ValueError("a TOPReward prompt needs at least one frame")
    intro = bp.TOPREWARD_INTRO.format(task=bp.task_text(instruction, hints))
    content = [{"type": "text", "text": intro}, *image_parts, {"type": "text", "text": bp.TOPREWARD_QUESTION}]
    return [{"role": "user", "content": content}]


@dataclass(frozen=True)
class TrueLogprob:
    """raw: log P("True") in (-inf, 0] used as the raw output (the floor when not listed); listed: whether
    "True" was among the alternatives; bound: when not listed, the smallest listed log-prob (the true
    value is below it), else None."""

    raw: float
    listed: bool
    bound: float | None = None


class AnswerNotFirst(ArsError, ValueError):
    """The reply did not start with the answer token (a thinking block came first)."""


def first_token(logprobs: Sequence[TokenLogprob] | None, reasoning: str | None) -> TokenLogprob:
    """The first completion token of a reply, checked to be an answer; raises LogprobsMissing or
    AnswerNotFirst with the setting to change."""
    think = "the model started with a thinking block, so the first token is not the answer: set "
    if reasoning:
        raise AnswerNotFirst(think + "vlm.thinking=false (or serve an instruct model)")
    if not logprobs:
        raise LogprobsMissing(
            "the reply has no token log-probs: the endpoint must support logprobs=true with top_logprobs "
            "(vLLM: start it with --max-logprobs >= curation.scorer.params.top_logprobs)"
        )
    if logprobs[0].token.strip().startswith("<think"):
        raise AnswerNotFirst(think + "vlm.thinking=false (or serve an instruct model)")
    return logprobs[0]


def true_logprob(first: TokenLogprob, floor: float = TOPREWARD_FLOOR) -> TrueLogprob:
    """log P("True") of the first completion token from its listed alternatives (see module doc)."""
    listed = set(first.top) | {(first.token, first.logprob)}  # the sampled token may not be in top
    matches = [lp for tok, lp in listed if tok.strip() == ANSWER and math.isfinite(lp)]
    if not matches:
        return TrueLogprob(float(floor), False, min(lp for _, lp in listed))
    peak = max(matches)
    total = peak + math.log(sum(math.exp(lp - peak) for lp in matches))  # log-sum-exp
    return TrueLogprob(min(0.0, total), True)


def to_progress(raw: Sequence[float], normalization: str) -> tuple[np.ndarray, int]:
    """(progress (N,) in [0, 1], number of raw values the linear clip at -30 changed)."""
    if normalization not in NORMALIZATIONS:
        known = ", ".join(NORMALIZATIONS)
        raise ValueError(f"normalization={normalization!r} is unknown; use one of: {known}")
    out = normalize(NORMALIZATIONS[normalization], np.asarray(raw, dtype=np.float64))
    return out.progress, out.clipped
