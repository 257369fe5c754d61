"""VLMClient token log-probs against the loopback server (a scripted TEST DOUBLE, not a model): the request
fields, per-query overrides, and parsing of the OpenAI logprobs shape (including bad entries)."""

import asyncio

import pytest
from loopback_server import ScriptedOpenAIServer, completion

from ars.vlm.client import VLMClient
from ars.vlm.config import VLMConfig
from ars.vlm.reply import TokenLogprob, parse_logprobs

USER = [{"role": "user", "content": "is it done?"}]


def _ask(server, **kw):
    async def go():
        cfg = VLMConfig(model="test-model", base_url=server.url, temperature=0.7, max_tokens=512)
        async with VLMClient(cfg) as client:
            return await client.chat(USER, None, "topreward", **kw)

    return asyncio.run(go())


def test_top_logprobs_request_and_reply():
    with ScriptedOpenAIServer() as server:
        server.script([completion("True", logprobs=[[("True", -0.25), ("False", -1.5), (" True", -4.0)]])])
        reply = _ask(server, max_tokens=1, top_logprobs=5, temperature=0.0)
        body = server.chat_bodies[0]
    assert body["logprobs"] is True and body["top_logprobs"] == 5
    assert body["max_tokens"] == 1 and body["temperature"] == 0.0  # per-query overrides of the config
    assert reply.logprobs == (
        TokenLogprob("True", -0.25, (("True", -0.25), ("False", -1.5), (" True", -4.0))),
    )


def test_no_logprobs_requested_none_returned():
    with ScriptedOpenAIServer() as server:
        server.script([completion("hi")])
        reply = _ask(server)
        body = server.chat_bodies[0]
    assert "logprobs" not in body and "top_logprobs" not in body
    assert body["temperature"] == 0.7 and body["max_tokens"] == 512
    assert reply.logprobs is None


def test_top_logprobs_out_of_the_api_range_is_refused_before_sending():
    with (
        ScriptedOpenAIServer() as server,
        pytest.raises(ValueError, match=r"top_logprobs must be in \[0, 20\]"),
    ):
        _ask(server, top_logprobs=50)


def test_parse_logprobs_skips_malformed_entries():
    raw = {
        "content": [
            {
                "token": "True",
                "logprob": -0.1,
                "top_logprobs": [{"token": "True", "logprob": -0.1}, {"x": 1}],
            },
            {"token": 5, "logprob": -0.1},  # not a token text
            {"token": "a", "logprob": "high"},  # not a number
            {"token": "b", "logprob": 0.5},  # a log-prob above 0
            {"token": "c", "logprob": float("nan")},
        ]
    }
    assert parse_logprobs(raw) == (TokenLogprob("True", -0.1, (("True", -0.1),)),)
    assert parse_logprobs(None) is None and parse_logprobs({"content": None}) is None
