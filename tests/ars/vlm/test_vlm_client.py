"""VLMClient against the scripted loopback server (a TEST DOUBLE, not a model): retries, errors, usage,
budget, request layout (thinking kwarg, extra_body, media fallback), API key handling, concurrency cap."""

import asyncio
import logging
import socket
import time

import numpy as np
import pytest
from loopback_server import Scripted, ScriptedOpenAIServer, completion, error

from ars.vlm.client import VLMClient
from ars.vlm.config import VLMConfig
from ars.vlm.errors import BudgetExceeded, VLMRequestError, VLMResponseError, VLMUnavailable
from ars.vlm.messages import assistant_message

USER = [{"role": "user", "content": "hello"}]
TOOL = {"type": "function", "function": {"name": "f", "description": "d", "parameters": {"type": "object"}}}


@pytest.fixture
def server():
    with ScriptedOpenAIServer() as s:
        yield s


class FakeSleep:
    """Records backoff delays instead of waiting."""

    def __init__(self):
        self.delays = []

    async def __call__(self, seconds):
        self.delays.append(seconds)


def _cfg(server, **kw):
    base = {"model": "test-model", "base_url": server.url, "backoff_s": 1.0, "max_backoff_s": 3.0}
    return VLMConfig(**{**base, **kw})


def _chat(cfg, messages=USER, tools=None, agent="primary", sleep=None, calls=1):
    async def go():
        async with VLMClient(cfg, sleep=sleep or FakeSleep()) as client:
            replies = [await client.chat(messages, tools, agent) for _ in range(calls)]
            return replies, client.usage()

    return asyncio.run(go())


def test_text_reply_and_reported_usage(server):
    server.script([completion("hi there", usage=(120, 7))])
    (reply,), usage = _chat(_cfg(server), agent="subagent")
    assert reply.text == "hi there" and reply.tool_calls == [] and reply.finish_reason == "stop"
    assert reply.usage["prompt_tokens"] == 120 and reply.usage["reported"] is True
    assert usage == {
        "subagent": {"queries": 1, "prompt_tokens": 120, "completion_tokens": 7, "unreported": 0}
    }


def test_retries_on_500_with_exponential_backoff(server):
    server.script([error(500, "boom"), error(502, "bad gateway"), error(503, "busy"), completion("ok")])
    sleep = FakeSleep()
    (reply,), _ = _chat(_cfg(server, max_retries=4), sleep=sleep)
    assert reply.text == "ok" and reply.attempts == 4
    d0, d1, d2 = sleep.delays
    assert 0.75 <= d0 <= 1.0 and 1.5 <= d1 <= 2.0 and 2.25 <= d2 <= 3.0  # doubling, capped at 3 s
    # Jitter is seeded: the same config retries on the same schedule.
    server.script([error(500, "boom"), error(502, "bad gateway"), error(503, "busy"), completion("ok")])
    again = FakeSleep()
    _chat(_cfg(server, max_retries=4), sleep=again)
    assert again.delays == sleep.delays


def test_gives_up_after_max_retries(server):
    server.script([error(500, "boom")] * 3)
    sleep = FakeSleep()
    with pytest.raises(VLMUnavailable, match=r"failed 3 attempt\(s\); last error: HTTP 500: boom"):
        _chat(_cfg(server, max_retries=2), sleep=sleep)
    assert len(sleep.delays) == 2 and len(server.chat_bodies) == 3


def test_429_honours_retry_after(server):
    server.script([error(429, "slow down", retry_after=7), error(429, "again"), completion("ok")])
    sleep = FakeSleep()
    (reply,), _ = _chat(_cfg(server), sleep=sleep)
    assert reply.text == "ok"
    assert sleep.delays[0] == 7.0  # the header, as given
    assert 0.75 * 2.0 <= sleep.delays[1] <= 2.0  # no header: the normal backoff of the second attempt


def test_503_honours_retry_after_and_every_retry_after_is_capped(server):
    server.script(
        [error(503, "loading", retry_after=7), error(429, "later", retry_after=3600), completion("ok")]
    )
    sleep = FakeSleep()
    (reply,), _ = _chat(_cfg(server, max_retry_after_s=120.0), sleep=sleep)
    assert reply.text == "ok" and sleep.delays == [7.0, 120.0]  # 503's header honoured; one hour capped


def test_the_breaker_takes_an_endpoint_out_after_consecutive_failures(server):
    from ars.vlm.errors import EndpointOutOfRotation
    from ars.vlm.health import EndpointHealth

    health = EndpointHealth(threshold=2)
    server.script([error(500, "a"), completion("ok"), error(500, "b"), error(500, "c")])
    cfg = _cfg(server, max_retries=0)

    async def go():
        async with VLMClient(cfg, sleep=FakeSleep(), health=health) as client:
            outcomes = []
            for _ in range(5):
                try:
                    outcomes.append((await client.chat(USER)).text)
                except VLMUnavailable as e:
                    outcomes.append(type(e).__name__)
            return outcomes

    # a success resets the count; two failures in a row open the breaker; then nothing is sent
    assert asyncio.run(go()) == [
        "VLMUnavailable",
        "ok",
        "VLMUnavailable",
        "VLMUnavailable",
        "EndpointOutOfRotation",
    ]
    assert health.is_open(cfg.base_url) and "HTTP 500: c" in health.reason(cfg.base_url)
    assert len(server.chat_bodies) == 4
    assert issubclass(EndpointOutOfRotation, VLMUnavailable)


def test_400_fails_at_once_naming_status_and_message(server):
    server.script([error(400, "Image content is not supported in tool messages"), completion("never sent")])
    sleep = FakeSleep()
    with pytest.raises(VLMRequestError) as e:
        _chat(_cfg(server), sleep=sleep)
    assert e.value.status == 400
    assert "HTTP 400" in str(e.value) and "not supported in tool messages" in str(e.value)
    assert "media_in_tool_messages=false" in str(e.value)  # the hint
    assert sleep.delays == [] and len(server.chat_bodies) == 1 and server.remaining == 1


def test_transport_errors_are_retried():
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cfg = VLMConfig(model="m", base_url=f"http://127.0.0.1:{port}/v1", max_retries=2)
    sleep = FakeSleep()
    with pytest.raises(VLMUnavailable, match="connection failed"):
        _chat(cfg, sleep=sleep)
    assert len(sleep.delays) == 2


def test_a_server_that_drops_the_connection_is_a_connection_failure_not_a_timeout():
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    srv.settimeout(5)

    def drop() -> None:  # accept, read the request, close without answering
        for _ in range(2):
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            conn.recv(65536)
            conn.close()

    t = threading.Thread(target=drop, daemon=True)
    t.start()
    cfg = VLMConfig(model="m", base_url=f"http://127.0.0.1:{srv.getsockname()[1]}/v1", max_retries=1)
    try:
        with pytest.raises(VLMUnavailable, match="connection failed") as e:
            _chat(cfg, sleep=FakeSleep())
    finally:
        srv.close()
    assert "no answer within" not in str(e.value)


def test_timeout_is_retried(server):
    # the timeout leaves a loaded machine seconds for the on-time reply; the late one is well past it
    server.script([completion("late", delay_s=6.0), completion("on time")])
    (reply,), _ = _chat(_cfg(server, timeout_s=2.0, max_retries=1))
    assert reply.text == "on time" and reply.attempts == 2


def test_malformed_tool_arguments_become_an_error_not_an_exception(server):
    server.script([completion(tool_calls=[("inspect", '{"start": 3, "end": '), ("readback", {"a": [1, 2]})])])
    (reply,), _ = _chat(_cfg(server), tools=[TOOL])
    bad, good = reply.tool_calls
    assert bad.name == "inspect" and bad.arguments is None and "not valid JSON" in bad.error
    assert bad.raw_arguments == '{"start": 3, "end": '
    assert good.arguments == {"a": [1, 2]} and good.error is None
    assert reply.finish_reason == "tool_calls"
    turn = assistant_message(reply)
    assert [c["function"]["arguments"] for c in turn["tool_calls"]] == [
        '{"start": 3, "end": ',
        '{"a": [1, 2]}',
    ]
    assert server.chat_bodies[0]["tools"] == [TOOL]


def test_usage_is_kept_per_agent_and_missing_usage_is_flagged(server):
    server.script(
        [
            completion("a", usage=(100, 10)),
            completion("b", usage=(200, 20)),
            completion("twelve chars", usage=None),
        ]
    )

    async def go():
        async with VLMClient(_cfg(server), sleep=FakeSleep()) as c:
            await c.chat(USER, None, "subagent")
            await c.chat(USER, None, "primary")
            missing = await c.chat(USER, None, "primary")
            return missing, c.usage(), c.spent_tokens, c.estimate_prompt(USER)

    missing, usage, spent, estimate = asyncio.run(go())
    assert missing.usage == {
        "prompt_tokens": estimate,
        "completion_tokens": 3,
        "reported": False,
        "prompt_estimate": estimate,
    }
    assert usage["subagent"] == {"queries": 1, "prompt_tokens": 100, "completion_tokens": 10, "unreported": 0}
    assert usage["primary"] == {
        "queries": 2,
        "prompt_tokens": 200 + estimate,
        "completion_tokens": 23,
        "unreported": 1,
    }
    assert spent == 330 + estimate + 3


def test_budget_is_checked_before_sending(server):
    server.script([completion("a", usage=(90, 5)), completion("never sent")])

    async def go():
        async with VLMClient(_cfg(server, token_budget=100), sleep=FakeSleep()) as c:
            await c.chat(USER)
            with pytest.raises(BudgetExceeded) as e:
                await c.chat(USER, agent="subagent")
            return e.value, c.usage()

    exc, usage = asyncio.run(go())
    assert exc.spent == 95 and exc.budget == 100
    assert "spent 95" in str(exc) and "budget 100" in str(exc) and "'subagent'" in str(exc)
    assert len(server.chat_bodies) == 1 and server.remaining == 1
    assert "subagent" not in usage


def test_thinking_kwarg_and_sampling_go_into_the_body(server):
    server.script([completion("x"), completion("y")])
    cfg = _cfg(
        server, thinking=False, temperature=0.7, top_p=0.9, max_tokens=64, seed=3, extra_body={"top_k": 20}
    )
    _chat(cfg)
    body = server.chat_bodies[0]
    assert body["chat_template_kwargs"] == {"enable_thinking": False}
    assert body["top_k"] == 20
    assert (body["temperature"], body["top_p"], body["max_tokens"], body["seed"]) == (0.7, 0.9, 64, 3)
    _chat(_cfg(server))  # thinking null: nothing sent, server defaults kept
    plain = server.chat_bodies[1]
    assert "chat_template_kwargs" not in plain and "temperature" not in plain and "top_k" not in plain


def test_thinking_kwarg_merges_with_other_template_kwargs(server):
    server.script([completion("x")])
    cfg = _cfg(server, thinking=True, extra_body={"chat_template_kwargs": {"preserve_thinking": True}})
    _chat(cfg)
    assert server.chat_bodies[0]["chat_template_kwargs"] == {
        "preserve_thinking": True,
        "enable_thinking": True,
    }
    assert cfg.extra_body == {"chat_template_kwargs": {"preserve_thinking": True}}  # config not mutated


@pytest.mark.parametrize("field", ["reasoning_content", "reasoning"])
def test_reasoning_is_read_from_either_field(server, field):
    server.script([completion("42", reasoning="17 + 25", reasoning_field=field)])
    (reply,), _ = _chat(_cfg(server))
    assert reply.reasoning == "17 + 25" and reply.text == "42" and not reply.inline_reasoning


def test_inline_think_block_without_reasoning_parser(server):
    server.script([completion("<think>\nadd them\n</think>\n\n42")])
    (reply,), _ = _chat(_cfg(server))
    assert (reply.text, reply.reasoning, reply.inline_reasoning) == ("42", "add them", True)


def test_media_fallback_layout_reaches_the_server(server):
    server.script([completion("seen"), completion("seen")])
    img = np.zeros((32, 32, 3), np.uint8)
    call = {"id": "call_0", "type": "function", "function": {"name": "f", "arguments": "{}"}}

    async def go(media_in_tool):
        cfg = _cfg(server, media_in_tool_messages=media_in_tool, image_format="jpeg")
        async with VLMClient(cfg, sleep=FakeSleep()) as c:
            history = [*USER, {"role": "assistant", "content": "", "tool_calls": [call]}]
            history += c.tool_result_messages("call_0", "1 frame", [img])
            await c.chat(history, [TOOL])

    asyncio.run(go(True))
    asyncio.run(go(False))
    inside, fallback = server.chat_bodies
    assert [m["role"] for m in inside["messages"]] == ["user", "assistant", "tool"]
    assert inside["messages"][2]["content"][1]["image_url"]["url"].startswith("data:image/jpeg;base64,")
    assert [m["role"] for m in fallback["messages"]] == ["user", "assistant", "tool", "user"]
    assert isinstance(fallback["messages"][2]["content"], str)
    assert fallback["messages"][3]["content"][1]["type"] == "image_url"


def test_api_key_is_sent_but_never_logged(server, monkeypatch, caplog):
    secret = "sk-loopback-secret-4242"
    monkeypatch.setenv("ARS_TEST_VLM_KEY", secret)
    server.api_key = secret
    server.script([error(500, "boom"), completion("ok")])
    caplog.set_level(logging.DEBUG)
    (reply,), _ = _chat(_cfg(server, api_key_env="ARS_TEST_VLM_KEY"))
    assert reply.text == "ok"
    assert server.requests[-1].headers["authorization"] == f"Bearer {secret}"
    assert caplog.text and secret not in caplog.text


def test_unset_key_sends_empty_and_says_so_at_debug(server, monkeypatch, caplog):
    monkeypatch.delenv("ARS_TEST_VLM_KEY", raising=False)
    server.script([completion("ok")])
    caplog.set_level(logging.DEBUG, logger="ars.vlm")
    _chat(_cfg(server, api_key_env="ARS_TEST_VLM_KEY"))
    assert server.requests[-1].headers["authorization"] == "Bearer EMPTY"
    (rec,) = [r for r in caplog.records if "ARS_TEST_VLM_KEY" in r.getMessage()]
    assert rec.levelno == logging.DEBUG


def test_concurrency_caps_requests_in_flight():
    with ScriptedOpenAIServer(latency_s=0.1, default=completion("ok")) as server:

        async def go():
            async with VLMClient(_cfg(server, concurrency=2), sleep=FakeSleep()) as c:
                return await asyncio.gather(*(c.chat(USER) for _ in range(6)))

        start = time.perf_counter()
        replies = asyncio.run(go())
        elapsed = time.perf_counter() - start
    assert len(replies) == 6 and server.max_in_flight == 2
    assert elapsed >= 0.3  # 6 requests, 2 at a time, 0.1 s each


def test_list_models(server):
    server.models = ["a", "b"]

    async def go():
        async with VLMClient(_cfg(server)) as c:
            return await c.list_models()

    assert asyncio.run(go()) == ["a", "b"]


def test_budget_reserves_queries_in_flight(server):
    server.script([completion("a", usage=(10, 2), delay_s=0.1), completion("never sent")])

    async def go():
        async with VLMClient(_cfg(server, token_budget=15), sleep=FakeSleep()) as c:
            assert c.estimate_prompt(USER) == 10  # "hello" = 2 + one message header 5 + reply header 3
            return await asyncio.gather(c.chat(USER), c.chat(USER), return_exceptions=True)

    first, second = asyncio.run(go())
    assert first.text == "a"
    assert isinstance(second, BudgetExceeded) and second.reserved == 10 and "in flight" in str(second)
    assert len(server.chat_bodies) == 1


def test_unusable_2xx_bodies_raise_a_vlm_error(server):
    server.script([Scripted(200, "not json"), Scripted(200, {"object": "chat.completion", "choices": []})])
    with pytest.raises(VLMResponseError, match="not JSON"):
        _chat(_cfg(server))
    with pytest.raises(VLMResponseError, match="no choices"):
        _chat(_cfg(server))
