"""The endpoint checks behind ``python -m ars.preflight`` (see that module for the command line).

Probes, in order: reachability and the model listed by ``GET /models``; tool calling; images in tool
messages (and the fallback of the image in a following user message, ``media_in_tool_messages``); usage
reporting; the thinking switch (``chat_template_kwargs``). Each check is a PASS/WARN/FAIL row with the
change that fixes a failure.
"""

from __future__ import annotations

import asyncio
import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ars.vlm.client import Reply, VLMClient
from ars.vlm.config import CONFIG_DIR, VLMConfig, config_fields
from ars.vlm.errors import VLMConfigError, VLMError, VLMRequestError, VLMUnavailable, hint_for
from ars.vlm.messages import function_tool, tool_result_messages

USAGE = "python -m ars.preflight vlm=NAME [vlm.KEY=VALUE ...]"
AGENT = "preflight"
PROBE_MAX_TOKENS = 4096  # completion cap per probe: room for a short thinking turn
TOOL_PARSER_FIX = (
    "start vLLM with --enable-auto-tool-choice --tool-call-parser <parser> "
    "(qwen3_coder for Qwen3.5/3.6 and Qwen3-Coder, hermes for Qwen2.5/Qwen3)"
)
_REACH_FIX = "start the server, or point vlm.base_url at it (http://HOST:PORT/v1)"

_NUMBER_TOOL = function_tool(
    "record_number",
    "Record one integer.",
    {"type": "object", "properties": {"n": {"type": "integer"}}, "required": ["n"]},
)
_IMAGE_TOOL = function_tool(
    "show_image", "Return the image to inspect.", {"type": "object", "properties": {}}
)
_RED = np.zeros((64, 64, 3), np.uint8)
_RED[..., 0] = 255


@dataclass
class Check:
    """One row of the report. ``status``: PASS, WARN, FAIL or SKIP."""

    name: str
    status: str
    detail: str
    fix: str | None = None


QUICK_PROMPT = "Reply with the single word: ok"  # the quick check's one tiny completion
QUICK_LIST_TIMEOUT_S = 10.0
QUICK_CHAT_TIMEOUT_S = 20.0


async def quick_checks(configs: Sequence[VLMConfig]) -> list[Check]:
    """The check a batch makes before it starts, for every endpoint at once (well under 30 s): the model is
    listed by ``GET /models`` and one tiny completion comes back. One Check per endpoint."""
    return list(await asyncio.gather(*(_quick(c) for c in configs)))


async def _quick(cfg: VLMConfig) -> Check:
    name = f"endpoint {cfg.base_url}"
    listing = dataclasses.replace(cfg, max_retries=0, timeout_s=min(cfg.timeout_s, QUICK_LIST_TIMEOUT_S))
    async with VLMClient(listing) as client:
        reach = await _check_models(client, listing)
    if reach.status == "FAIL":
        return Check(name, "FAIL", reach.detail, reach.fix)
    chat = dataclasses.replace(
        cfg, max_retries=0, timeout_s=min(cfg.timeout_s, QUICK_CHAT_TIMEOUT_S), token_budget=None
    )
    messages = [{"role": "user", "content": QUICK_PROMPT}]
    try:
        async with VLMClient(chat) as client:
            await client.chat(messages, None, AGENT, max_tokens=8)
    except VLMRequestError as e:
        fix = hint_for(e.status, e.server_message) or "python -m ars.preflight shows what the server accepts"
        return Check(
            name,
            "FAIL",
            f"{cfg.base_url} refused a tiny completion: HTTP {e.status}: {e.server_message[:200]}",
            fix,
        )
    except VLMError as e:
        return Check(
            name, "FAIL", f"{cfg.base_url}: a tiny completion failed: {one_line(e)[:300]}", _REACH_FIX
        )
    return Check(name, "PASS", f"{cfg.base_url} serves {cfg.model!r} and answers")


async def run_checks(cfg: VLMConfig) -> list[Check]:
    """Probe the endpoint of ``cfg``; one Check per numbered step of the module doc."""
    probe = dataclasses.replace(
        cfg, max_retries=min(cfg.max_retries, 1), timeout_s=min(cfg.timeout_s, 120.0), token_budget=None
    )
    replies: list[Reply] = []
    async with VLMClient(probe) as client:
        reach = await _check_models(client, probe)
        if reach.status == "FAIL":
            rest = ("tool calling", "images in tool messages", "usage reporting", "thinking switch")
            return [reach, *(Check(n, "SKIP", "endpoint not usable") for n in rest)]
        tools = await _check_tools(client, replies)
        media = await _check_media(probe, replies)
    thinking = await _check_thinking(probe, replies)
    return [reach, tools, media, _check_usage(replies), thinking]


async def _check_models(client: VLMClient, cfg: VLMConfig) -> Check:
    name = "endpoint and model"
    try:
        ids = await client.list_models()
    except VLMUnavailable as e:
        return Check(name, "FAIL", f"cannot reach {cfg.base_url}: {e.last_error}", _REACH_FIX)
    except VLMError as e:
        return Check(name, "FAIL", f"cannot list models at {cfg.base_url}: {one_line(e)}", _REACH_FIX)
    if cfg.model not in ids:
        served = ", ".join(ids) or "none"
        fix = f"set vlm.model={ids[0]}" if ids else "load a model on the server"
        return Check(
            name,
            "FAIL",
            f"model {cfg.model!r} is not served (served: {served})",
            f"{fix}, or --served-model-name",
        )
    return Check(name, "PASS", f"{cfg.base_url} serves {cfg.model!r}")


async def _check_tools(client: VLMClient, replies: list[Reply]) -> Check:
    name = "tool calling"
    messages = [
        {"role": "user", "content": "Call the function record_number with n = 7. Do not reply in text."}
    ]
    limit = _probe_tokens(client.cfg)
    try:
        reply = await client.chat(messages, [_NUMBER_TOOL], AGENT, max_tokens=limit)
    except VLMRequestError as e:
        fix = hint_for(e.status, e.server_message) or TOOL_PARSER_FIX
        return Check(name, "FAIL", f"HTTP {e.status}: {e.server_message}", fix)
    except VLMError as e:
        return Check(name, "FAIL", one_line(e), _REACH_FIX)
    replies.append(reply)
    if not reply.tool_calls:
        if "<tool_call>" in reply.text or "<function=" in reply.text:
            return Check(
                name,
                "FAIL",
                "the model wrote the call as plain text; no parser picked it up",
                TOOL_PARSER_FIX,
            )
        if reply.finish_reason == "length":
            return Check(
                name,
                "FAIL",
                f"the reply used up the probe's {limit} tokens before any tool call",
                "rerun; if it repeats, the model thinks too long on simple calls (try vlm.thinking=false)",
            )
        return Check(name, "FAIL", f"no tool call in the reply (text: {reply.text[:80]!r})", TOOL_PARSER_FIX)
    call = reply.tool_calls[0]
    if call.error is not None:
        return Check(
            name,
            "FAIL",
            f"malformed tool call: {call.error}",
            "use the --tool-call-parser made for this model",
        )
    if call.name != "record_number":
        return Check(name, "FAIL", f"called unknown function {call.name!r}", TOOL_PARSER_FIX)
    if (call.arguments or {}).get("n") != 7:
        return Check(name, "WARN", f"well-formed call, but arguments {call.arguments} (asked for n = 7)")
    return Check(name, "PASS", "record_number(n=7) came back as a structured tool call")


async def _ask_colour(cfg: VLMConfig, media_in_tool: bool, replies: list[Reply]) -> tuple[bool, str]:
    """(saw the red image, what happened) for one layout of a tool result carrying an image."""
    call_id = "call_preflight_image"
    messages = [
        {
            "role": "user",
            "content": "Call show_image, then answer in one word: the colour filling the image it returns.",
        },
        {
            "role": "assistant",
            "content": "",
            "tool_calls": [
                {"id": call_id, "type": "function", "function": {"name": "show_image", "arguments": "{}"}}
            ],
        },
        *tool_result_messages(
            call_id, "Here is the image.", [_RED], media_in_tool, cfg.image_format, cfg.jpeg_quality
        ),
    ]
    try:
        async with VLMClient(cfg) as client:
            reply = await client.chat(messages, [_IMAGE_TOOL], AGENT, max_tokens=_probe_tokens(cfg))
    except VLMRequestError as e:
        return False, f"rejected (HTTP {e.status}: {e.server_message[:120]})"
    except VLMError as e:
        return False, f"failed ({one_line(e)[:160]})"
    replies.append(reply)
    if "red" in reply.text.lower():
        return True, "the model named the colour"
    return False, f"ignored (answer {reply.text[:60]!r})"


async def _check_media(cfg: VLMConfig, replies: list[Reply]) -> Check:
    name = "images in tool messages"
    in_tool, how = await _ask_colour(cfg, True, replies)
    if in_tool:
        note = "" if cfg.media_in_tool_messages else " (media_in_tool_messages=true would also work)"
        return Check(name, "PASS", f"an image inside a tool message was read{note}")
    in_user, how_user = await _ask_colour(cfg, False, replies)
    if not in_user:
        return Check(
            name,
            "FAIL",
            f"the image was not read in either layout: in the tool message {how}; in a user turn {how_user}",
            "serve a vision model and allow images (--limit-mm-per-prompt '{\"image\": N}')",
        )
    if cfg.media_in_tool_messages:
        return Check(
            name,
            "FAIL",
            f"an image inside a tool message was {how}; in a following user message it was read",
            "set vlm.media_in_tool_messages=false",
        )
    return Check(name, "PASS", f"media in a following user message works (inside the tool message: {how})")


def _check_usage(replies: list[Reply]) -> Check:
    name = "usage reporting"
    if not replies:
        return Check(name, "SKIP", "no reply to inspect")
    reported = sum(1 for r in replies if r.usage["reported"])
    if reported == len(replies):
        return Check(name, "PASS", f"all {len(replies)} replies reported prompt and completion tokens")
    return Check(
        name,
        "WARN",
        f"{len(replies) - reported} of {len(replies)} replies reported no usage; those count offline "
        "estimates (flagged 'unreported')",
        "check any proxy between the client and the server; vLLM reports usage by default",
    )


async def _check_thinking(cfg: VLMConfig, replies: list[Reply]) -> Check:
    name = "thinking switch"
    if cfg.thinking is None:
        return Check(name, "SKIP", "thinking=null: no chat_template_kwargs are sent")
    messages = [{"role": "user", "content": "What is 17 + 25? Answer with the number only."}]
    got: dict[bool, Reply] = {}
    for on in (True, False):
        try:
            async with VLMClient(dataclasses.replace(cfg, thinking=on)) as client:
                got[on] = await client.chat(messages, None, AGENT, max_tokens=_probe_tokens(cfg))
        except VLMRequestError as e:
            sent = f"{cfg.thinking_kwarg}={str(on).lower()}"
            detail = f"{sent} was rejected: HTTP {e.status}: {e.server_message[:120]}"
            return Check(
                name, "FAIL", detail, "set vlm.thinking=null (this server has no such template switch)"
            )
        except VLMError as e:
            return Check(name, "FAIL", one_line(e), _REACH_FIX)
        replies.append(got[on])
    on_r, off_r = got[True], got[False]
    kw = cfg.thinking_kwarg
    if on_r.reasoning and on_r.inline_reasoning:
        return Check(
            name,
            "WARN",
            "reasoning arrives inline in the content (<think>...</think>); the client splits it off",
            "start vLLM with --reasoning-parser qwen3",
        )
    if not on_r.reasoning:
        return Check(
            name,
            "WARN",
            f"no reasoning came back with {kw}=true",
            "start vLLM with --reasoning-parser qwen3, or set vlm.thinking=null if the model cannot think",
        )
    if off_r.reasoning:
        return Check(
            name,
            "WARN",
            f"reasoning still came back with {kw}=false",
            f"check vlm.thinking_kwarg ({kw!r}) for this model",
        )
    return Check(name, "PASS", f"reasoning with {kw}=true ({len(on_r.reasoning)} chars), none with false")


def _probe_tokens(cfg: VLMConfig) -> int:
    return min(cfg.max_tokens or PROBE_MAX_TOKENS, PROBE_MAX_TOKENS)


def one_line(e: BaseException) -> str:
    """An error message on one line (servers return multi-line bodies)."""
    return " ".join(str(e).split())


def format_report(cfg: VLMConfig, checks: Sequence[Check], seconds: float) -> str:
    """The table printed by the CLI, verdict last."""
    width = max(len(c.name) for c in checks) + 2
    lines = [
        f"VLM preflight: config {cfg.name}, model {cfg.model!r}, endpoint {cfg.base_url} ({seconds:.1f} s)",
        f"  {'#':<2} {'check':<{width}} {'result':<7} detail",
    ]
    for i, c in enumerate(checks, 1):
        lines.append(f"  {i:<2} {c.name:<{width}} {c.status:<7} {c.detail}")
        if c.fix and c.status in ("FAIL", "WARN"):
            lines.append(f"  {'':<2} {'':<{width}} {'':<7} -> {c.fix}")
    fails = sum(c.status == "FAIL" for c in checks)
    warns = sum(c.status == "WARN" for c in checks)
    if fails:
        lines.append(f"verdict: NOT READY, {fails} failed check(s); apply the fixes above and rerun")
    else:
        lines.append(f"verdict: READY, the workflow can run with this config ({warns} warning(s))")
    return "\n".join(lines)


def parse_args(argv: Sequence[str]) -> tuple[str, list[str]]:
    """(config name, KEY=VALUE overrides) from ``vlm=NAME`` and ``vlm.KEY=VALUE`` tokens."""
    name: str | None = None
    overrides: list[str] = []
    keys = ", ".join(config_fields())
    for tok in argv:
        key, sep, value = tok.partition("=")
        if not sep:
            raise VLMConfigError(f"argument {tok!r} is not KEY=VALUE; usage: {USAGE}")
        if key == "vlm":
            if name is not None:
                raise VLMConfigError("vlm= given twice")
            name = value
        elif key.startswith("vlm."):
            field = key[4:]
            if field.split(".", 1)[0] not in config_fields():
                raise VLMConfigError(f"unknown key {key!r}; vlm.KEY takes one of: {keys}")
            overrides.append(f"{field}={value}")
        else:
            raise VLMConfigError(f"unknown key {key!r}; use vlm=NAME and vlm.KEY=VALUE ({USAGE})")
    if not name:
        known = ", ".join(sorted(p.stem for p in CONFIG_DIR.glob("*.yaml")))
        raise VLMConfigError(f"missing vlm=NAME (known: {known})")
    return name, overrides
