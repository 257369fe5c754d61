"""The GVL-style scorer end to end through the real VLM client against the loopback server (a scripted
TEST DOUBLE that answers from the pixels it receives; no model): shuffled frames are mapped back to time
order, retries on unparseable replies, endpoint failures, parameter errors."""

import json

import pytest
from baseline_helpers import INSTRUCTION, frames_shown, trajectory, vlm
from loopback_server import ScriptedOpenAIServer, completion, error

from ars.scorers import ScorerParamsError, make_scorer

T = 11


def linear_answer(body):
    """Reply with 100 * frame / T for every label but the reference: time-linear progress, whatever the
    presentation order."""
    shown = frames_shown(body)
    lines = [f"Frame {k}: {round(100 * f / T)}%" for k, f in enumerate(shown, start=1) if k > 1]
    return completion("\n".join(lines), usage=(900, 40))


@pytest.mark.parametrize("order", ["shuffled", "chronological"])
def test_frames_are_mapped_back_to_time_order(order, tmp_path):
    (tmp_path / "hints.yaml").write_text(f'"{INSTRUCTION}": "the plate is the round white one"\n')
    with ScriptedOpenAIServer(default=linear_answer) as server:
        scorer = make_scorer("gvl", vlm=vlm(server.url), order=order, hints=str(tmp_path / "hints.yaml"))
        score = scorer.score(trajectory(T + 1))
        (body,) = server.chat_bodies
    assert score.status == "ok", score.error
    assert score.frames == list(range(T + 1))
    assert score.progress == [round(100 * f / T) / 100 for f in range(T + 1)]  # time-linear after mapping
    assert score.points is None and score.extra["percent"][-1] == 100.0
    shown = frames_shown(body)
    assert shown == score.extra["presentation"] and shown[0] == 0 and sorted(shown) == score.frames
    assert (shown == sorted(shown)) == (order == "chronological")
    text = json.dumps(body["messages"])
    assert "Task-specific hints:\\n- the plate is the round white one" in text and INSTRUCTION in text
    assert score.usage == {
        "gvl": {"queries": 1, "prompt_tokens": 900, "completion_tokens": 40, "unreported": 0}
    }
    assert score.provenance["order"] == order and score.provenance["hints"]


def test_shuffle_is_reproducible_and_differs_between_episodes():
    with ScriptedOpenAIServer(default=linear_answer) as server:
        scorer = make_scorer("gvl", vlm=vlm(server.url), seed=3)
        a, b = scorer.score(trajectory(T + 1)), scorer.score(trajectory(T + 1))
        c = scorer.score(trajectory(T + 1, index=1))
    assert a.extra["presentation"] == b.extra["presentation"] != c.extra["presentation"]


def test_max_frames_samples_evenly_and_keeps_native_frames():
    with ScriptedOpenAIServer(default=linear_answer) as server:
        score = make_scorer("gvl", vlm=vlm(server.url), max_frames=4).score(trajectory(T + 1))
        assert sorted(frames_shown(server.chat_bodies[0])) == [0, 4, 7, 11]
    assert score.frames == [0, 4, 7, 11] and score.progress == [0.0, 0.36, 0.64, 1.0]


def test_unparseable_reply_is_retried_then_named():
    with ScriptedOpenAIServer() as server:
        server.script([completion("The robot seems to make progress."), linear_answer])
        ok = make_scorer("gvl", vlm=vlm(server.url), max_attempts=2).score(trajectory(T + 1))
        server.script([completion("no idea"), completion("Frame 2: 10%", finish_reason="length")])
        bad = make_scorer("gvl", vlm=vlm(server.url), max_attempts=2).score(trajectory(T + 1))
    assert ok.status == "ok" and ok.extra["attempts"] == 2 and ok.usage["gvl"]["queries"] == 2
    assert bad.status == "failed" and "unparseable reply after 2 attempt(s)" in bad.error
    assert "labels 3, 4, 5" in bad.error and "cut off at vlm.max_tokens" in bad.error
    assert not bad.extra.get("infrastructure")
    assert bad.usage["gvl"]["queries"] == 2 and bad.extra["reply"] == "Frame 2: 10%"


def test_endpoint_failure_is_an_infrastructure_failure():
    with ScriptedOpenAIServer() as server:
        server.script([error(400, "at most 8 images per prompt")])
        score = make_scorer("gvl", vlm=vlm(server.url)).score(trajectory(T + 1))
    assert (
        score.status == "failed" and "VLMRequestError" in score.error and "limit-mm-per-prompt" in score.error
    )
    assert score.extra["infrastructure"] is True


def test_one_frame_episode_needs_no_query():
    with ScriptedOpenAIServer() as server:
        score = make_scorer("gvl", vlm=vlm(server.url)).score(trajectory(1))
        assert server.chat_bodies == []
    assert score.status == "ok" and score.frames == [0] and score.progress == [0.0]


@pytest.mark.parametrize(
    "params, match",
    [
        ({}, "gvl needs a VLM endpoint: add vlm=qwen36_27b_vllm"),
        ({"vlm": {"name": "sim_oracle"}}, "test double that only plays the ARS tool workflow"),
        ({"vlm": vlm("http://x/v1"), "order": "reversed"}, "order='reversed' is unknown; use one of: "),
        ({"vlm": vlm("http://x/v1"), "max_frames": 1}, "max_frames must be an integer >= 2"),
        ({"vlm": vlm("http://x/v1"), "max_attempts": 0}, "max_attempts must be an integer >= 1"),
        ({"vlm": vlm("http://x/v1"), "hints": "/nope.yaml"}, "hints file /nope.yaml not found"),
        ({"vlm": vlm("http://x/v1"), "shuffle": True}, "unexpected keyword argument 'shuffle'"),
    ],
)
def test_bad_params_name_the_key(params, match):
    with pytest.raises(ScorerParamsError, match=match):
        make_scorer("gvl", **params)
