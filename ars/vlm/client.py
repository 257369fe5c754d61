"""Async client for one OpenAI-compatible VLM endpoint (vLLM, SGLang, ...): chat with tools and images.

Adds, on top of ``openai.AsyncOpenAI``: a cap on requests in flight (``concurrency``), retries with
exponential backoff and jitter on transport errors and 5xx, the server's Retry-After on 429 and 503
(capped at ``max_retry_after_s``), immediate clear failure on other 4xx, a circuit breaker shared by the
run (``health``: an endpoint whose requests keep failing every retry is taken out of rotation),
per-agent usage, the per-run token budget, vLLM options (thinking switch, ``extra_body``) and token
log-probs (``top_logprobs``, for scorers that read answer-token probabilities).
The API key is read from the environment variable named by ``api_key_env`` and never logged; when that
variable is unset the placeholder ``EMPTY`` is sent (vLLM accepts any key unless it was started with
``--api-key``).
"""

from __future__ import annotations

import asyncio
import copy
import json
import logging
import os
import random
import time
from collections.abc import Awaitable, Callable, Sequence
from typing import Any, TypeVar

import openai
from openai.types.chat import ChatCompletion

from ars.vlm.config import VLMConfig
from ars.vlm.errors import EndpointOutOfRotation, VLMRequestError, VLMResponseError, VLMUnavailable
from ars.vlm.health import EndpointHealth
from ars.vlm.messages import Image, image_part, tool_result_messages
from ars.vlm.reply import (
    THINK_CLOSE,
    Reply,
    ToolCall,
    parse_logprobs,
    parse_tool_calls,
    reasoning_of,
    split_inline_reasoning,
)
from ars.vlm.request_body import encode_body
from ars.vlm.tokens import count_message_tokens, get_family, text_tokens
from ars.vlm.usage import UsageMeter

__all__ = ["VLMClient", "Reply", "ToolCall"]

log = logging.getLogger("ars.vlm")
T = TypeVar("T")
Sleep = Callable[[float], Awaitable[None]]
_JITTER = 0.25  # a backoff delay is shortened by up to this fraction, so clients do not retry in step


class VLMClient:
    """Chat with one endpoint. One client per run: it holds the usage totals and the budget.

    ``sleep`` (an async callable taking seconds) and ``rng`` replace the backoff's waiting and jitter in
    tests; by default jitter is seeded with ``cfg.seed`` (0 when unset), so retry timing is reproducible.
    """

    def __init__(
        self,
        cfg: VLMConfig,
        *,
        sleep: Sleep | None = None,
        rng: random.Random | None = None,
        health: EndpointHealth | None = None,
    ) -> None:
        self.cfg = cfg
        self.health = health if health is not None else EndpointHealth(cfg.breaker_failures)
        key = os.environ.get(cfg.api_key_env)
        if not key:
            log.debug(
                "environment variable %s is unset or empty; sending the placeholder API key 'EMPTY'",
                cfg.api_key_env,
            )
            key = "EMPTY"
        self._oa = openai.AsyncOpenAI(
            base_url=cfg.base_url,
            api_key=key,
            timeout=cfg.timeout_s,
            max_retries=0,
            http_client=_http_client(cfg),
        )
        self._sleep: Sleep = sleep or asyncio.sleep
        self._rng = rng or random.Random(cfg.seed if cfg.seed is not None else 0)
        self._sem = asyncio.Semaphore(cfg.concurrency)
        self._meter = UsageMeter(cfg.token_budget)
        self._family = get_family(cfg.token_family)

    # ----------------------------------------------------------------------------------------- queries

    async def chat(
        self,
        messages: Sequence[dict[str, Any]],
        tools: Sequence[dict[str, Any]] | None = None,
        agent: str = "primary",
        *,
        tool_choice: str | dict[str, Any] | None = None,
        max_tokens: int | None = None,
        top_logprobs: int | None = None,
        temperature: float | None = None,
    ) -> Reply:
        """One chat completion. Raises BudgetExceeded (before sending), VLMRequestError, VLMUnavailable,
        VLMResponseError; never raises on what the model wrote (see ToolCall.error).

        ``max_tokens`` and ``temperature`` override the config's for this query. ``top_logprobs`` (0..20,
        the OpenAI limit; vLLM caps it at its ``--max-logprobs``) asks for ``logprobs=true`` and that many
        alternatives per completion token; they come back in ``Reply.logprobs``.
        """
        if not messages:
            raise ValueError("chat() needs at least one message")
        if top_logprobs is not None and not (0 <= int(top_logprobs) <= 20):
            raise ValueError(f"top_logprobs must be in [0, 20] (the OpenAI API limit), got {top_logprobs}")
        estimate = self.estimate_prompt(messages, tools)
        kwargs = self._request(messages, tools, tool_choice, max_tokens)
        if top_logprobs is not None:
            kwargs["logprobs"] = True
            kwargs["top_logprobs"] = int(top_logprobs)
        if temperature is not None:
            kwargs["temperature"] = float(temperature)
        # post(), not chat.completions.create(): create() walks every request's params against the SDK's
        # TypedDicts (~1 ms for one image), an identity transform for the plain dicts sent here; the body
        # is serialised here, with its images spliced in rather than escaped (ars.vlm.request_body)
        extra = kwargs.pop("extra_body", None) or {}
        body = encode_body({**kwargs, **extra})
        self._meter.reserve(estimate, agent)
        start = time.perf_counter()
        try:
            resp, attempts = await self._with_retries(
                lambda: self._oa.post("/chat/completions", content=body, cast_to=ChatCompletion),
                "POST /chat/completions",
            )
        finally:
            self._meter.release(estimate)
        reply = self._parse(resp, estimate, attempts, time.perf_counter() - start)
        u = reply.usage
        self._meter.record(agent, u["prompt_tokens"], u["completion_tokens"], u["reported"])
        log.debug(
            "VLM %s query: %d prompt + %d completion tokens (%s), %d attempt(s), %.2f s, finish=%s",
            agent,
            u["prompt_tokens"],
            u["completion_tokens"],
            "reported" if u["reported"] else "estimated",
            attempts,
            reply.latency_s,
            reply.finish_reason,
        )
        return reply

    async def list_models(self) -> list[str]:
        """Ids of the models the endpoint serves (GET /models)."""
        page, _ = await self._with_retries(lambda: self._oa.models.list(), "GET /models")
        return [str(m.id) for m in getattr(page, "data", [])]

    async def aclose(self) -> None:
        await self._oa.close()

    async def __aenter__(self) -> VLMClient:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.aclose()

    # ------------------------------------------------------------------------------ usage and helpers

    def usage(self) -> dict[str, dict[str, int]]:
        """{agent: {"queries", "prompt_tokens", "completion_tokens", "unreported"}} so far (tokens)."""
        return self._meter.snapshot()

    @property
    def spent_tokens(self) -> int:
        """Prompt + completion tokens of all finished queries of this client."""
        return self._meter.spent

    def estimate_prompt(
        self, messages: Sequence[dict[str, Any]], tools: Sequence[dict[str, Any]] | None = None
    ) -> int:
        """Offline estimate of the prompt tokens of a request, with this endpoint's token rule."""
        return count_message_tokens(messages, tools, self._family, self.cfg.min_pixels, self.cfg.max_pixels)

    def image_part(self, image: Image) -> dict[str, Any]:
        """An image content part encoded with this config's format and quality."""
        return image_part(image, self.cfg.image_format, self.cfg.jpeg_quality)

    def tool_result_messages(
        self, call_id: str, text: str, images: Sequence[Image] = ()
    ) -> list[dict[str, Any]]:
        """Tool result message(s) laid out as this endpoint needs (``media_in_tool_messages``)."""
        return tool_result_messages(
            call_id,
            text,
            images,
            self.cfg.media_in_tool_messages,
            self.cfg.image_format,
            self.cfg.jpeg_quality,
        )

    # -------------------------------------------------------------------------------------- internals

    def _request(
        self,
        messages: Sequence[dict[str, Any]],
        tools: Sequence[dict[str, Any]] | None,
        tool_choice: str | dict[str, Any] | None,
        max_tokens: int | None,
    ) -> dict[str, Any]:
        cfg = self.cfg
        kw: dict[str, Any] = {"model": cfg.model, "messages": list(messages)}
        for name, value in (
            ("temperature", cfg.temperature),
            ("top_p", cfg.top_p),
            ("max_tokens", max_tokens if max_tokens is not None else cfg.max_tokens),
            ("seed", cfg.seed),
        ):
            if value is not None:
                kw[name] = value
        if tools:
            kw["tools"] = list(tools)
            if tool_choice is not None:
                kw["tool_choice"] = tool_choice
        body = copy.deepcopy(cfg.extra_body)
        if cfg.thinking is not None:
            body.setdefault("chat_template_kwargs", {})[cfg.thinking_kwarg] = cfg.thinking
        if body:
            kw["extra_body"] = body
        return kw

    def _backoff(self, attempt: int) -> float:
        """Seconds to wait after failed attempt ``attempt`` (0-based): doubling, capped, jittered down."""
        base = min(self.cfg.max_backoff_s, self.cfg.backoff_s * 2.0**attempt)
        return base * (1.0 - _JITTER * self._rng.random())

    async def _with_retries(self, call: Callable[[], Awaitable[T]], what: str) -> tuple[T, int]:
        """(result, attempts) of ``call`` under the concurrency cap, retried as the module doc says. The
        outcome is reported to ``health``: a success closes the endpoint's breaker, a request that failed
        every retry counts towards opening it; an endpoint already out of rotation fails at once."""
        base = self.cfg.base_url
        if self.health.is_open(base):
            raise EndpointOutOfRotation(base, self.health.reason(base))
        try:
            result = await self._attempts(call, what)
        except VLMUnavailable as e:
            self.health.record(base, ok=False, reason=e.last_error)
            raise
        self.health.record(base, ok=True)
        return result

    async def _attempts(self, call: Callable[[], Awaitable[T]], what: str) -> tuple[T, int]:
        url = f"{self.cfg.base_url} ({what})"
        attempts = self.cfg.max_retries + 1
        last = "no attempt made"
        for attempt in range(attempts):
            delay: float | None = None
            try:
                async with self._sem:
                    return await call(), attempt + 1
            except openai.RateLimitError as e:
                last = f"HTTP 429 rate limited: {server_message(e)}"
                delay = retry_after_s(e)
            except openai.APIStatusError as e:
                if e.status_code < 500:
                    raise VLMRequestError(e.status_code, server_message(e), url, self.cfg.model) from None
                last = f"HTTP {e.status_code}: {server_message(e)}"
                if e.status_code == 503:  # overloaded or starting: the server may say when to come back
                    delay = retry_after_s(e)
            except openai.APITimeoutError as e:
                root = _root_cause(e)
                if root is e or isinstance(root, TimeoutError) or "Timeout" in type(root).__name__:
                    last = f"no answer within timeout_s={self.cfg.timeout_s} s"
                else:  # openai's aiohttp transport reports every connection error as a connect timeout
                    last = f"connection failed: {type(root).__name__}: {root}"
            except openai.APIConnectionError as e:
                cause = e.__cause__ or e
                last = f"connection failed: {type(cause).__name__}: {cause}"
            except json.JSONDecodeError as e:
                raise VLMResponseError(f"{url} answered 2xx with a body that is not JSON: {e}") from None
            if self.health.is_open(self.cfg.base_url):  # other requests tripped the breaker meanwhile
                break
            if attempt + 1 < attempts:
                if delay is None:
                    delay = self._backoff(attempt)
                elif delay > self.cfg.max_retry_after_s:
                    log.warning(
                        "VLM %s: the server asked to retry after %.0f s; capped at vlm.max_retry_after_s=%g",
                        what,
                        delay,
                        self.cfg.max_retry_after_s,
                    )
                    delay = self.cfg.max_retry_after_s
                log.warning(
                    "VLM %s attempt %d/%d failed (%s); retrying in %.2f s",
                    what,
                    attempt + 1,
                    attempts,
                    last,
                    delay,
                )
                await self._sleep(delay)
        raise VLMUnavailable(attempt + 1, last, url)

    def _parse(self, resp: Any, estimate: int, attempts: int, latency_s: float) -> Reply:
        choices = getattr(resp, "choices", None)
        if not choices:
            raise VLMResponseError(
                f"{self.cfg.base_url} returned no choices for model {self.cfg.model!r}: {str(resp)[:300]}"
            )
        choice = choices[0]
        msg = choice.message
        content = msg.content if isinstance(msg.content, str) else ""
        reasoning = reasoning_of(msg)
        inline = False
        if reasoning is None and THINK_CLOSE in content:
            content, reasoning = split_inline_reasoning(content)
            inline = True
        calls = parse_tool_calls(getattr(msg, "tool_calls", None))
        usage = getattr(resp, "usage", None)
        prompt = getattr(usage, "prompt_tokens", None)
        completion = getattr(usage, "completion_tokens", None)
        reported = isinstance(prompt, int) and isinstance(completion, int)
        if not reported:
            written = content + (reasoning or "") + "".join(c.name + c.raw_arguments for c in calls)
            prompt, completion = estimate, text_tokens(written, self._family)
        return Reply(
            text=content,
            reasoning=reasoning,
            tool_calls=calls,
            finish_reason=str(choice.finish_reason or ""),
            usage={
                "prompt_tokens": int(prompt),
                "completion_tokens": int(completion),
                "reported": reported,
                "prompt_estimate": estimate,
            },
            attempts=attempts,
            latency_s=latency_s,
            inline_reasoning=inline,
            extra={"model": getattr(resp, "model", None), "id": getattr(resp, "id", None)},
            logprobs=parse_logprobs(getattr(choice, "logprobs", None)),
        )


def _http_client(cfg: VLMConfig) -> Any:
    """The HTTP client under the SDK: openai's aiohttp transport, at most max(1000, ``cfg.concurrency``)
    connections (aiohttp keeps every idle one alive; ``max_keepalive_connections`` is httpx's).

    openai's default httpx pool keeps at most 100 idle keep-alive connections (above that, every wave of
    requests closes and reopens the surplus) and scans all its connections on each request event, which
    made a 256-way batch CPU-bound in the client (bench/bench_vlm_batch.py). Falls back to httpx with
    ``cfg.concurrency`` keep-alive connections when openai is older or lacks its ``aiohttp`` extra.
    """
    limits = type(openai.DEFAULT_CONNECTION_LIMITS)(
        max_connections=max(1000, cfg.concurrency), max_keepalive_connections=cfg.concurrency
    )
    try:
        return openai.DefaultAioHttpClient(limits=limits, timeout=cfg.timeout_s)
    except (AttributeError, RuntimeError):  # no DefaultAioHttpClient, or its aiohttp extra is missing
        return openai.DefaultAsyncHttpxClient(limits=limits, timeout=cfg.timeout_s)


def _root_cause(e: BaseException) -> BaseException:
    while e.__cause__ is not None:
        e = e.__cause__
    return e


def server_message(e: openai.APIStatusError) -> str:
    """The human-readable message of an error response (vLLM, OpenAI and FastAPI shapes), shortened."""
    body = e.body
    msg: Any = None
    if isinstance(body, dict):
        msg = body.get("message") or body.get("detail") or body.get("error")
        if isinstance(msg, dict):
            msg = msg.get("message")
    elif isinstance(body, str):
        msg = body
    if not msg:
        try:
            msg = e.response.text
        except Exception:  # noqa: BLE001 - a body we cannot read is reported as empty
            msg = ""
    return " ".join(str(msg).split())[:500]


def retry_after_s(e: openai.APIStatusError) -> float | None:
    """The Retry-After header in seconds, or None when absent or not a number of seconds."""
    raw = e.response.headers.get("retry-after")
    try:
        value = float(raw) if raw is not None else None
    except ValueError:
        return None
    return value if value is not None and value >= 0 else None
