"""The TOPReward scorer end to end through the real VLM client against the loopback server (a scripted
TEST DOUBLE whose log-probs are numbers the test chose, keyed on the frames each request shows; no
model): one query per prefix, the request fields, both normalisations, the floor, failures."""

import json
import math

import numpy as np
import pytest
from baseline_helpers import INSTRUCTION, frames_shown, trajectory, vlm
from loopback_server import ScriptedOpenAIServer, completion, error

from ars.scorers import ScorerParamsError, make_scorer

T = 9
NOT_LISTED = 3  # the prefix ending here gets alternatives without "True"


def raw_for(t: int) -> float:
    return -2.5 * (T - t)  # -22.5 at frame 0 .. 0 at the last frame


def answer(body):
    t = frames_shown(body)[-1]
    if t == NOT_LISTED:
        return completion(
            "False", logprobs=[[("False", -0.02), ("No", -5.0), ("false", -8.0)]], usage=(50, 1)
        )
    top = [("True", raw_for(t)), ("False", math.log1p(-math.exp(raw_for(t))) if t < T else -20.0)]
    return completion("True", logprobs=[sorted(top, key=lambda x: -x[1])], usage=(50, 1))


def _score(server, **params):
    return make_scorer("topreward", vlm=vlm(server.url), top_logprobs=5, **params).score(trajectory(T + 1))


def test_one_query_per_prefix_and_both_normalisations(tmp_path):
    (tmp_path / "hints.yaml").write_text(f'"{INSTRUCTION}": ["the cube is red", "the plate is white"]\n')
    with ScriptedOpenAIServer(default=answer) as server:
        score = _score(server, hints=str(tmp_path / "hints.yaml"))
        bodies = server.chat_bodies
    assert score.status == "ok", score.error
    assert sorted(frames_shown(b)[-1] for b in bodies) == list(range(T + 1))  # one query per prefix
    assert all(frames_shown(b) == list(range(frames_shown(b)[-1] + 1)) for b in bodies)  # 0..t, in order
    body = bodies[0]
    assert (body["logprobs"], body["top_logprobs"], body["max_tokens"], body["temperature"]) == (
        True,
        5,
        1,
        0.0,
    )
    assert "Task-specific hints:\\n- the cube is red\\n- the plate is white" in json.dumps(body["messages"])
    raw = [raw_for(t) if t != NOT_LISTED else -30.0 for t in range(T + 1)]
    assert score.frames == list(range(T + 1)) and score.extra["raw_logprob"] == pytest.approx(raw)
    linear = [(r + 30) / 30 for r in raw]
    assert score.progress == pytest.approx(linear) and score.extra["progress_linear"] == pytest.approx(linear)
    assert score.extra["progress_prob"] == pytest.approx(np.exp(raw).tolist())
    assert score.extra["true_not_listed"] == {str(NOT_LISTED): -8.0} and score.extra["clipped"] == 0
    assert score.usage["topreward"] == {
        "queries": T + 1,
        "prompt_tokens": 50 * (T + 1),
        "completion_tokens": T + 1,
        "unreported": 0,
    }


def test_probability_convention():
    with ScriptedOpenAIServer(default=answer) as server:
        score = _score(server, normalization="prob")
    assert score.progress == pytest.approx(score.extra["progress_prob"]) and score.progress[-1] == 1.0
    assert score.provenance["normalization"] == "prob"


def test_stride_and_max_frames_set_the_native_frames():
    with ScriptedOpenAIServer(default=answer) as server:
        score = _score(server, prefix_stride=4, max_frames=3)
        shown = sorted((frames_shown(b) for b in server.chat_bodies), key=lambda s: s[-1])
    assert score.frames == [0, 4, 8, 9] and shown == [[0], [0, 2, 4], [0, 4, 8], [0, 4, 9]]


def test_prefix_queries_run_concurrently_up_to_the_endpoint_cap():
    with ScriptedOpenAIServer(default=answer, latency_s=0.02) as server:
        score = make_scorer("topreward", vlm=vlm(server.url, concurrency=3)).score(trajectory(T + 1))
        assert 1 < server.max_in_flight <= 3
    assert score.status == "ok" and len(score.frames) == T + 1


def test_a_failed_query_fails_the_episode_as_infrastructure():
    def flaky(body):
        return error(400, "bad request") if frames_shown(body)[-1] == 5 else answer(body)

    with ScriptedOpenAIServer(default=flaky) as server:
        score = _score(server)
    assert score.status == "failed" and "VLMRequestError" in score.error and score.extra["infrastructure"]


def test_missing_logprobs_and_thinking_replies_are_named_failures():
    with ScriptedOpenAIServer(default=completion("True")) as server:
        score = _score(server)
    assert score.status == "failed" and "LogprobsMissing" in score.error and "--max-logprobs" in score.error
    assert not score.extra.get("infrastructure")
    thinking = completion("True", reasoning="first I look", logprobs=[[("True", -0.1)]])
    with ScriptedOpenAIServer(default=thinking) as server:
        score = _score(server)
    assert score.status == "failed" and "vlm.thinking=false" in score.error


@pytest.mark.parametrize(
    "params, match",
    [
        ({}, "topreward needs a VLM endpoint"),
        ({"vlm": vlm("http://x/v1", thinking=True)}, "set vlm.thinking=false"),
        ({"vlm": vlm("http://x/v1"), "normalization": "minmax"}, "use one of: linear, prob"),
        ({"vlm": vlm("http://x/v1"), "top_logprobs": 21}, r"top_logprobs must be an integer in \[1, 20\]"),
        ({"vlm": vlm("http://x/v1"), "prefix_stride": 0}, "prefix_stride must be an integer >= 1"),
        ({"vlm": vlm("http://x/v1"), "max_frames": 0}, "max_frames must be an integer >= 1"),
    ],
)
def test_bad_params_name_the_key(params, match):
    with pytest.raises(ScorerParamsError, match=match):
        make_scorer("topreward", **params)
