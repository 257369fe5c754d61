"""A scoring run with a bad endpoint stops at once with the cause, and an endpoint that dies mid-batch is
taken out of rotation. GVL (one query per episode) talks to the loopback server (a scripted TEST DOUBLE,
not a model) on the tiny fixture datasets."""

import time

import pytest
from factories import curate_on_fixture, datasets_override
from loopback_server import ScriptedOpenAIServer, completion, error

from ars.scoring.errors import EndpointCheckFailed, ScoringStopped


def _endpoint(url, *extra):
    return ["curation=gvl", "vlm=openai_compatible", f"vlm.base_url={url}", "vlm.model=test-model", *extra]


def _closed_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _cached(tmp_path):
    return sorted(p.name for p in (tmp_path / "score_cache").rglob("r/*.json"))


def test_a_down_endpoint_stops_the_run_before_any_episode_naming_it(tiny_data, tmp_path):
    url = f"http://127.0.0.1:{_closed_port()}/v1"
    t0 = time.perf_counter()
    with pytest.raises(EndpointCheckFailed, match=f"cannot reach {url}"):
        curate_on_fixture(tiny_data, tmp_path, _endpoint(url))
    print(f"down endpoint reported after {time.perf_counter() - t0:.1f} s")  # the bound: 30 s
    assert _cached(tmp_path) == []


@pytest.mark.parametrize(
    ("server_kw", "expected"),
    [
        ({"models": ("other-model",)}, r"model 'test-model' is not served \(served: other-model\)"),
        ({"api_key": "right-key"}, r"HTTP 401.*export it in the variable named by vlm.api_key_env"),
    ],
)
def test_a_wrong_model_or_a_missing_key_fails_the_quick_check_with_the_fix(server_kw, expected):
    import asyncio
    import re

    from ars.vlm.config import VLMConfig
    from ars.vlm.preflight import quick_checks

    with ScriptedOpenAIServer(default=completion("ok"), **server_kw) as server, ScriptedOpenAIServer() as up:
        configs = [VLMConfig(model="test-model", base_url=u) for u in (server.url, up.url)]
        bad, good = asyncio.run(quick_checks(configs))
        assert server.chat_bodies == [] or "api_key" in server_kw  # a wrong model gets no completion
    assert bad.status == "FAIL" and re.search(expected, f"{bad.detail} -> {bad.fix}"), bad
    assert good.status == "FAIL" and "script exhausted" in good.detail  # each endpoint is checked on its own


def test_the_score_command_exits_2_with_the_named_error(tiny_data, tmp_path, capsys):
    from ars.score import main

    url = f"http://127.0.0.1:{_closed_port()}/v1"
    argv = [
        f"out={tmp_path / 'out'}",
        "dataset=lerobot",
        datasets_override(tiny_data["demos"], tiny_data["rollouts"], names=("d", "r")),
        f"paths.data_dir={tmp_path}",
        "progress_bars=false",
        *_endpoint(url),
    ]
    assert main(argv) == 2
    assert "the VLM endpoint check before scoring failed, nothing was scored" in capsys.readouterr().err


def _dies_after(n_ok: int):
    """Quick check and ``n_ok`` answers, then every request fails with 500 (the server broke)."""
    seen = {"n": 0}

    def reply(body):
        seen["n"] += 1
        if seen["n"] <= 1 + n_ok:
            return completion("Frame 2: 50%\n" + "\n".join(f"Frame {k}: 100%" for k in range(3, 40)))
        return error(500, "CUDA error: device lost")

    return reply


def test_an_endpoint_that_dies_mid_batch_stops_it_and_keeps_what_finished(tiny_data, tmp_path):
    fast = ["vlm.max_retries=1", "vlm.backoff_s=0.01", "vlm.breaker_failures=1", "curation.concurrency=1"]
    with ScriptedOpenAIServer(default=_dies_after(1)) as server:
        with pytest.raises(
            ScoringStopped, match=r"no VLM endpoint left.*1 episode\(s\) are scored.*1 failed, 1 not run"
        ) as e:
            curate_on_fixture(tiny_data, tmp_path, _endpoint(server.url, *fast))
        sent = len(server.chat_bodies)
    assert "CUDA error: device lost" in str(e.value)
    assert sent == 1 + 1 + 2  # the check, one good episode, one failing twice (a retry); then nothing
    assert len(_cached(tmp_path)) == 2  # the good one, and the failed one marked infrastructure


def test_a_second_endpoint_takes_over_when_the_first_dies(tiny_data, tmp_path):
    fast = ["vlm.max_retries=0", "vlm.backoff_s=0.01", "vlm.breaker_failures=1", "curation.concurrency=1"]
    with (
        ScriptedOpenAIServer(default=_dies_after(0)) as bad,
        ScriptedOpenAIServer(default=_dies_after(99)) as good,
    ):
        extra = [*fast, f"+vlm.extra_endpoints=[{good.url}]", "curation.min_completion=0.5"]
        _, result = curate_on_fixture(tiny_data, tmp_path, _endpoint(bad.url, *extra))
    # episodes 2 and 4 start on the first endpoint: 2 fails there and opens its breaker, 4 goes to the second
    assert result["n_failed_episodes"] == 1 and len(good.chat_bodies) == 1 + 2
