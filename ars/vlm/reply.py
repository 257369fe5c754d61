"""A model's answer to one query, parsed from a chat completion without ever raising on model output.

Malformed tool-call arguments become ``ToolCall.error`` (the harness shows the error to the model and
lets it retry); reasoning is taken from the server's ``reasoning_content``/``reasoning`` field, or split
off an inline ``<think>...</think>`` block when the server runs without a reasoning parser. Token
log-probabilities (requested with ``top_logprobs``) are kept per completion token as the server sent them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

THINK_OPEN, THINK_CLOSE = "<think>", "</think>"


@dataclass(frozen=True)
class ToolCall:
    """One function call requested by the model. ``arguments`` is None exactly when ``error`` is set."""

    id: str
    name: str
    arguments: dict[str, Any] | None
    error: str | None
    raw_arguments: str


@dataclass(frozen=True)
class TokenLogprob:
    """One completion token with its natural-log probability and the server's top alternatives.

    ``top``: (token text, log-prob) pairs as listed by the server, most likely first; a list rather than a
    dict because two token ids can decode to the same text.
    """

    token: str
    logprob: float
    top: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class Reply:
    """The parsed answer.

    ``usage``: ``prompt_tokens`` and ``completion_tokens`` (tokens; the server's figures when ``reported``
    is True, else offline estimates) and ``prompt_estimate`` (the offline estimate of the prompt, kept
    for calibrating the estimator against reported counts).
    """

    text: str
    reasoning: str | None
    tool_calls: list[ToolCall]
    finish_reason: str
    usage: dict[str, Any]
    attempts: int = 1  # HTTP attempts it took (1 = no retry)
    latency_s: float = 0.0  # seconds from the first attempt to the parsed reply, retries included
    inline_reasoning: bool = False  # reasoning was split off the content (no server reasoning parser)
    extra: dict[str, Any] = field(default_factory=dict)  # model name, response id
    logprobs: tuple[TokenLogprob, ...] | None = None  # per completion token; None when the server sent none


def parse_arguments(raw: Any) -> tuple[dict[str, Any] | None, str | None, str]:
    """(arguments, error, raw_text) of a tool call's ``arguments`` field; never raises.

    An empty string means no arguments ({}); anything that is not a JSON object is an error.
    """
    if isinstance(raw, dict):  # some servers send the object itself
        return raw, None, json.dumps(raw)
    if raw is None:
        return {}, None, ""
    text = str(raw)
    if not text.strip():
        return {}, None, text
    try:
        value = json.loads(text)
    except json.JSONDecodeError as e:
        return None, f"arguments are not valid JSON ({e.msg} at character {e.pos}): {text[:200]!r}", text
    if not isinstance(value, dict):
        return None, f"arguments must be a JSON object, got {type(value).__name__}: {text[:200]!r}", text
    return value, None, text


def parse_tool_calls(raw_calls: list[Any] | None) -> list[ToolCall]:
    """ToolCalls from the ``tool_calls`` of a completion message (objects or dicts)."""
    out: list[ToolCall] = []
    for i, call in enumerate(raw_calls or []):
        get = call.get if isinstance(call, dict) else lambda k, c=call: getattr(c, k, None)
        fn = get("function") or {}
        fget = fn.get if isinstance(fn, dict) else lambda k, f=fn: getattr(f, k, None)
        call_id = get("id") or f"call_{i}"
        name = fget("name")
        args, error, raw = parse_arguments(fget("arguments"))
        if not name:
            args, error = None, "the tool call has no function name"
        out.append(
            ToolCall(id=str(call_id), name=str(name or ""), arguments=args, error=error, raw_arguments=raw)
        )
    return out


def split_inline_reasoning(content: str) -> tuple[str, str | None]:
    """(text, reasoning) of content that may start with a ``<think>`` block or end one with ``</think>``."""
    if THINK_CLOSE not in content:
        return content, None
    head, tail = content.split(THINK_CLOSE, 1)
    head = head.strip()
    if head.startswith(THINK_OPEN):
        head = head[len(THINK_OPEN) :]
    return tail.strip(), head.strip()


def reasoning_of(message: Any) -> str | None:
    """The server-separated reasoning of a completion message (vLLM/SGLang field names), or None."""
    extra = getattr(message, "model_extra", None) or {}
    for key in ("reasoning_content", "reasoning"):
        value = extra.get(key) if key in extra else getattr(message, key, None)
        if isinstance(value, str) and value:
            return value
    return None


def _get(obj: Any, key: str) -> Any:
    return obj.get(key) if isinstance(obj, dict) else getattr(obj, key, None)


def _logprob(value: Any) -> float | None:
    """A finite-or--inf float log-prob, or None when the value is not a number <= 0."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    v = float(value)
    return v if v <= 0.0 and v == v else None  # v == v drops NaN


def parse_logprobs(raw: Any) -> tuple[TokenLogprob, ...] | None:
    """Token log-probs from a choice's ``logprobs`` field (OpenAI shape ``{"content": [{"token", "logprob",
    "top_logprobs": [{"token", "logprob"}, ...]}, ...]}``, objects or dicts); never raises.

    Entries without a token text or a numeric log-prob <= 0 are skipped. Returns None when the field is
    absent or has no ``content`` list (the server ignored the request for log-probs).
    """
    content = _get(raw, "content") if raw is not None else None
    if not isinstance(content, list | tuple):
        return None
    out: list[TokenLogprob] = []
    for entry in content:
        token, lp = _get(entry, "token"), _logprob(_get(entry, "logprob"))
        if not isinstance(token, str) or lp is None:
            continue
        top: list[tuple[str, float]] = []
        for alt in _get(entry, "top_logprobs") or []:
            t, a = _get(alt, "token"), _logprob(_get(alt, "logprob"))
            if isinstance(t, str) and a is not None:
                top.append((t, a))
        out.append(TokenLogprob(token, lp, tuple(top)))
    return tuple(out)
