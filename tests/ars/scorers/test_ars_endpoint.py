"""ARS through the real VLM client against the loopback OpenAI-compatible server (a scripted TEST DOUBLE
that plays tool calls; no model): contexts, media, retries, parallel calls and usage per agent."""

import json

import numpy as np
from loopback_server import ScriptedOpenAIServer, completion, error

from ars.data.trajectory import Trajectory
from ars.scorers import make_scorer


def _vlm(base_url: str, **settings) -> dict:
    """A vlm config for the loopback server (fast backoff; images inside tool messages unless set)."""
    return {
        "name": "loopback",
        "base_url": base_url,
        "model": "test-model",
        "backoff_s": 0.01,
        "media_in_tool_messages": True,
        **settings,
    }


def _traj() -> Trajectory:
    frames = np.random.default_rng(1).integers(0, 255, size=(30, 16, 16, 3), dtype=np.uint8)
    return Trajectory.from_frames(frames, "put the red cube on the plate", outcome=True)


def _seg(a, b, v0, v1):
    return {"start": a, "end": b, "start_value": v0, "end_value": v1, "confidence": 4, "explanation": "seen"}


SCRIPT = [
    # E, subagent: the 30-frame video is ev0 in its opening
    completion(
        tool_calls=[
            (
                "add_observations",
                {
                    "observations": [
                        {
                            "start": 0,
                            "end": 14,
                            "description": "approach",
                            "evidence_ids": ["ev0"],
                            "confidence": 4,
                        },
                        {
                            "start": 15,
                            "end": 29,
                            "description": "carry and place",
                            "evidence_ids": ["ev0"],
                            "confidence": 4,
                        },
                    ]
                },
            )
        ]
    ),
    completion(tool_calls=[("complete_stage", '{"oops": ')]),  # malformed arguments: answered, not fatal
    error(500, "overloaded"),  # retried by the client
    completion(tool_calls=[("complete_stage", {}), ("read_metadata", {})]),  # the 2nd is not run in stage V
    # V, primary, fresh context
    completion(tool_calls=[("inspect_visual", {"start": 0, "end": 20, "num_frames": 21})]),
    completion(tool_calls=[("confirm_observations", {"ids": ["obs1"], "evidence_ids": ["ev0"]})]),  # blocked
    completion(tool_calls=[("confirm_observations", {"ids": ["obs1"], "evidence_ids": ["ev1"]})]),
    completion(tool_calls=[("inspect_visual", {"start": 8, "end": 29, "num_frames": 22, "mode": "clip"})]),
    completion(
        tool_calls=[
            ("confirm_observations", {"ids": ["obs2"], "evidence_ids": ["ev2"]}),
            ("complete_stage", {}),
        ]
    ),
    # P, same context: several calls in one reply
    completion(
        "writing the curve",
        tool_calls=[
            ("edit_progress_segments", {"segments": [_seg(0, 14, 0, 400), _seg(15, 29, 400, 1000)]}),
            ("validate_progress", {}),
            ("write_summary", {"summary": "placed", "needs_review": False}),
            ("complete_stage", {}),
        ],
    ),
]


def test_full_workflow_against_an_openai_compatible_endpoint():
    with ScriptedOpenAIServer() as server:
        server.script(SCRIPT)
        vlm = _vlm(server.url, thinking=False)
        score = make_scorer("ars", vlm=vlm, use_outcome=True, max_attempts=1).score(_traj())
        bodies = server.chat_bodies
    assert score.status == "ok", score.error
    assert score.points[14] == 400 and score.points[-1] == 1000
    assert score.usage["subagent"]["queries"] == 3 and score.usage["primary"]["queries"] == 6
    first, verify = bodies[0], bodies[4]  # bodies[2] is the request answered with 500
    assert "Stage E" in first["messages"][0]["content"] and "Terminal outcome label: success" in json.dumps(
        first
    )
    assert sum(p["type"] == "image_url" for p in first["messages"][2]["content"]) == 30  # the full video, ev0
    assert len(verify["messages"]) == 2 and "Proposed timeline" in json.dumps(verify["messages"][1])
    assert "carry and place" not in json.dumps(
        verify["messages"][0]
    ) and "add_observations" not in json.dumps(
        verify["messages"]
    )  # the subagent's history stays in its own context
    names = {t["function"]["name"] for t in verify["tools"]}
    assert {"confirm_observations", "merge_observations"} <= names and "edit_progress_segments" not in names
    assert first["chat_template_kwargs"]["enable_thinking"] is False
    tool_msgs = [m for m in bodies[6]["messages"] if m["role"] == "tool"]
    assert "was not acquired during verification" in json.dumps(
        tool_msgs[-1]
    )  # the blocked confirm, fed back
    malformed = [t for t in score.trace if t["tool"] == "complete_stage" and not t["ok"]]
    assert len(malformed) == 1 and "not valid JSON" in malformed[0]["message"]  # traced and counted
    assert "not valid JSON" in json.dumps(bodies[2]["messages"][-1])
    assert "read_metadata" not in [t["tool"] for t in score.trace]
    assert [t["tool"] for t in score.trace][-4:] == [
        "edit_progress_segments",
        "validate_progress",
        "write_summary",
        "complete_stage",
    ]


def test_episodes_spread_over_several_endpoints():
    import asyncio

    frames = np.random.default_rng(1).integers(0, 255, size=(30, 16, 16, 3), dtype=np.uint8)
    trajs = [
        Trajectory.from_frames(frames, "put the red cube on the plate", outcome=True, index=i) for i in (0, 1)
    ]
    with ScriptedOpenAIServer() as a, ScriptedOpenAIServer() as b:
        a.script(SCRIPT)
        b.script(SCRIPT)
        vlm = _vlm(a.url, extra_endpoints=[b.url])
        scorer = make_scorer("ars", vlm=vlm, use_outcome=True, max_attempts=1)

        async def both():
            try:
                return await asyncio.gather(*(scorer.ascore(t) for t in trajs))
            finally:
                await scorer.aclose()

        scores = asyncio.run(both())
        assert a.remaining == 0 and b.remaining == 0  # one episode per endpoint
        assert scorer.provenance()["vlm"]["extra_endpoints"] == [b.url]
    assert all(s.status == "ok" for s in scores)
    assert scores[0].usage == scores[1].usage and scores[0].usage["primary"]["queries"] == 6


def test_media_outside_tool_messages_follow_all_tool_results():
    """Servers that take only text in tool messages: every tool result of a reply comes first, right
    after the assistant turn, then the images in user messages (the order the OpenAI API accepts)."""
    script = [
        completion(
            tool_calls=[
                ("inspect_visual", {"start": 0, "end": 9}),
                ("inspect_visual", {"start": 10, "end": 29}),
            ]
        ),
        completion(tool_calls=[("read_metadata", {})]),
    ]
    with ScriptedOpenAIServer() as server:
        server.script(script)
        vlm = _vlm(server.url, media_in_tool_messages=False)
        make_scorer("ars", vlm=vlm, max_attempts=1).score(_traj())
        second = server.chat_bodies[1]["messages"]
    roles = [m["role"] for m in second]
    i = roles.index("assistant")
    assert roles[i : i + 5] == ["assistant", "tool", "tool", "user", "user"]
    assert all(isinstance(m["content"], str) for m in second[i + 1 : i + 3])  # no images in tool messages


def test_unreachable_endpoint_is_an_infrastructure_failure_that_reruns_retry(tmp_path):
    """A down endpoint uses up the attempts quickly, keeps the usage of every attempt, and is not counted
    against curation.max_runs, so the next batch run retries the episode."""
    import socket

    from ars.scoring.batch import BatchSettings, _score_one, runs_of
    from ars.scoring.score_cache import ScoreCache

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]  # nothing listens here once closed
    vlm = _vlm(f"http://127.0.0.1:{port}/v1", max_retries=1)
    scorer = make_scorer("ars", vlm=vlm, max_attempts=3)
    traj = _traj()
    cache = ScoreCache(tmp_path, scorer.provenance())
    import asyncio

    score = asyncio.run(_score_one(scorer, traj, cache, None, BatchSettings()))
    assert score.status == "failed" and "VLMUnavailable" in score.error
    assert score.extra["infrastructure"] and score.extra["attempts"] == 3
    assert runs_of(score) == (0, 1)  # no run used up; one run failed on the endpoint


def test_usage_sums_over_attempts():
    """The first attempt fails in the harness (a turn limit), the second succeeds: both are counted."""
    first_attempt = [completion(tool_calls=[("read_metadata", {})])] * 3
    with ScriptedOpenAIServer() as server:
        server.script(first_attempt + SCRIPT)
        vlm = _vlm(server.url)
        scorer = make_scorer(
            "ars", vlm=vlm, use_outcome=True, max_attempts=2, harness={"max_turns_per_stage": 2}
        )
        score = scorer.score(_traj())
    assert score.status == "failed"  # the scripted second attempt needs more than 2 calls per stage too
    assert score.extra["attempts"] == 2 and score.usage["subagent"]["queries"] >= 3 + 2
