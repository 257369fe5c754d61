"""The ARS harness driven by scripted tool calls: stage exposure, every check, and the result."""

import numpy as np
import pytest
from scripted import full_session, inspect, obs, ok, propose, trajectory, verify

from ars.agent.session import open_session
from ars.harness.settings import HarnessSettings


def test_tools_by_stage_follow_the_tool_table():
    s = full_session()
    assert s.stage == "E" and s.agent == "subagent"
    e_tools = set(s.tool_names())
    assert {"inspect_visual", "add_observations", "revise_observations", "complete_stage"} <= e_tools
    assert not {"merge_observations", "confirm_observations", "edit_progress_segments"} & e_tools
    ids = propose(s)
    assert s.stage == "V" and s.agent == "primary"
    assert {"merge_observations", "confirm_observations", "add_observations"} <= set(s.tool_names())
    verify(s, ids)
    assert s.stage == "P"
    p_tools = set(s.tool_names())
    assert "add_observations" not in p_tools and "read_observations" in p_tools
    assert {
        "read_progress",
        "summarize_progress",
        "edit_progress_segments",
        "calibrate_progress_curve",
    } <= p_tools
    schema = {t["function"]["name"]: t for t in s.tool_schemas()}
    assert schema["edit_progress_segments"]["type"] == "function"


def test_workflow_variants_expose_only_their_tools_and_agents():
    single = full_session(workflow="single_context")
    assert single.agent == "primary"
    propose(single)
    assert single.stage == "V" and single.agent == "primary"
    blind = full_session(workflow="no_inspection_no_verification")
    assert "inspect_visual" not in blind.tool_names()
    out = blind.call("inspect_visual", {"start": 0, "end": 5})
    assert not out["ok"] and "unknown tool" in out["message"]
    assert (
        blind.opening()["text"].count("Evidence ev0 follows") == 1
    )  # the video shown at the start is citable
    ok(blind, "add_observations", observations=[obs(0, 140, ["ev0"])])
    ok(blind, "complete_stage")
    assert blind.stage == "P"  # no verification stage
    with pytest.raises(ValueError, match="known workflows: full, single_context"):
        full_session(workflow="fancy")


def test_bad_calls_return_messages_and_never_raise():
    s = full_session()
    assert "available now" in s.call("teleport", {})["message"]
    wrong = s.call("edit_progress_segments", {"segments": []})
    assert not wrong["ok"] and "not available in stage E (only in P)" in wrong["message"]
    assert "arguments.start is required" in s.call("inspect_visual", {"end": 3})["message"]
    assert "must be an integer" in s.call("inspect_visual", {"start": "a", "end": 3})["message"]
    assert "not valid JSON" in s.call("inspect_visual", "{start: 1")["message"]
    assert (
        "unknown field(s) ['speed']"
        in s.call("inspect_visual", {"start": 0, "end": 3, "speed": 2})["message"]
    )
    out = s.call("add_observations", {"observations": [obs(0, 10, ["ev0"], confidence=9)]})
    assert "confidence must be <= 5" in out["message"]
    assert not s.call("inspect_visual", {"start": 5, "end": 500})["ok"]
    assert all(not t["ok"] for t in s.trace)


def test_cited_evidence_must_cover_the_whole_interval_as_in_the_paper_trace():
    s = full_session()
    a = inspect(s, 0, 100)
    b = inspect(s, 90, 140)
    ids = ok(s, "add_observations", observations=[obs(0, 94, [a]), obs(95, 140, [b])])["data"]["ids"]
    blocked = s.call("revise_observations", {"observations": [{"id": ids[1], "start": 46, "end": 126}]})
    assert not blocked["ok"] and "[46, 89]" in blocked["message"]
    assert s.call("read_observations")["data"]["observations"][1]["start"] == 95  # unchanged
    ok(
        s,
        "revise_observations",
        observations=[{"id": ids[1], "start": 46, "end": 126, "evidence_ids": [b, a]}],
    )
    assert not s.call("add_observations", {"observations": [obs(0, 5, ["ev99"])]})["ok"]


def test_proposal_completes_only_when_the_trajectory_is_covered():
    s = full_session(n_frames=60)  # short: the full video is ev0
    assert s.opening()["media"] and len(s.opening()["media"]) == 60
    ok(s, "add_observations", observations=[obs(0, 20, ["ev0"]), obs(31, 50, ["ev0"])])
    out = s.call("complete_stage", {})
    assert not out["ok"] and out["data"]["unmet"] == [
        "frames not covered by any observation: [21, 30], [51, 59]"
    ]
    assert s.stage == "E"
    ok(s, "add_observations", observations=[obs(21, 30, ["ev0"]), obs(51, 59, ["ev0"])])
    ok(s, "complete_stage")
    assert s.stage == "V"


def test_full_workflow_starts_a_fresh_context_for_verification():
    s = full_session()
    assert s.take_context_start() is True and s.take_context_start() is False
    propose(s)
    assert s.take_context_start() is True  # primary agent: new conversation with the proposed timeline
    text = s.opening()["text"]
    assert "Proposed timeline" in text and "[0, 70]" in text and "[71, 140]" in text
    single = full_session(workflow="single_context")
    single.take_context_start()
    propose(single)
    assert single.take_context_start() is False  # same conversation continues


def test_long_video_is_not_shown_whole():
    s = full_session(n_frames=141, settings=HarnessSettings(initial_video_max_frames=64))
    assert "inspect it in segments" in s.opening()["text"] and not s.state.evidence.items


def test_confirmation_needs_verification_evidence_with_boundary_context():
    s = full_session(settings=HarnessSettings(boundary_window=5))
    ids = propose(s)  # obs [0, 70] and [71, 140], cited to a proposal-stage tile
    out = s.call("confirm_observations", {"ids": [ids[1]], "evidence_ids": ["ev0"]})
    assert not out["ok"] and "was not acquired during verification" in out["message"]
    coarse = inspect(s, 0, 140, 8)  # every 20 frames: no frame within 5 of the boundary at 71
    out = s.call("confirm_observations", {"ids": [ids[1]], "evidence_ids": [coarse]})
    assert not out["ok"] and "need one in [66, 70]" in out["message"]
    inside = inspect(s, 71, 140, 4)
    before = inspect(s, 68, 70, 2)
    ok(s, "confirm_observations", ids=[ids[1]], evidence_ids=[inside, before])  # last event: no "after"
    first = s.call("confirm_observations", {"ids": [ids[0]], "evidence_ids": [inside]})
    assert "no inspected frame inside [0, 70]" in first["message"]
    after = inspect(s, 60, 75, 16)  # inside and just after; the event starts at 0 so nothing before is needed
    ok(s, "confirm_observations", ids=[ids[0]], evidence_ids=[after])
    assert s.call("read_observations")["data"]["diagnostics"]["unconfirmed"] == []


def test_revision_and_merge_reset_confirmation_and_gate_verification():
    s = full_session()
    ids = propose(s)
    verify_ev = inspect(s, 0, 140, 64)
    ok(s, "confirm_observations", ids=ids, evidence_ids=[verify_ev])
    ok(s, "revise_observations", observations=[{"id": ids[0], "description": "reaches for the cube"}])
    out = s.call("complete_stage", {})
    assert not out["ok"] and f"unconfirmed observations: {ids[0]}" in out["message"]
    merged = ok(
        s, "merge_observations", ids=ids, description="the whole task", evidence_ids=[verify_ev], confidence=3
    )
    new = merged["data"]["ids"][0]
    assert [o["id"] for o in s.call("read_observations")["data"]["observations"]] == [new]
    assert not s.call("complete_stage", {})["ok"]
    ok(s, "confirm_observations", ids=[new], evidence_ids=[verify_ev])
    ok(s, "complete_stage")
    assert s.stage == "P"


def _to_progress(**kw):
    s = full_session(**kw)
    verify(s, propose(s))
    return s


def _seg(start, end, v0, v1):
    return {
        "start": start,
        "end": end,
        "start_value": v0,
        "end_value": v1,
        "confidence": 4,
        "explanation": "seen",
    }


def test_progress_must_be_validated_then_summarised_then_completed():
    s = _to_progress()
    assert (
        "validate_progress must pass"
        in s.call("write_summary", {"summary": "x", "needs_review": False})["message"]
    )
    ok(s, "edit_progress_segments", segments=[_seg(0, 70, 0, 400)])
    v = s.call("validate_progress", {})
    assert not v["ok"] and "frames without a value: [71, 140]" in v["message"]
    ok(s, "edit_progress_segments", segments=[_seg(71, 140, 400, 1000)])
    ok(s, "validate_progress")
    ok(s, "write_summary", summary="placed the cube", needs_review=False)
    edited = ok(s, "edit_progress_segments", segments=[_seg(100, 100, 700, 700)])  # pointwise edit
    assert "validate_progress and write_summary again" in edited["message"]
    assert "not validated" in s.call("complete_stage", {})["message"]
    ok(s, "validate_progress")
    assert "no summary" in s.call("complete_stage", {})["message"]
    ok(s, "write_summary", summary="placed the cube", needs_review=True)
    ok(s, "complete_stage")
    r = s.result()
    assert s.stage == "done" and r.status == "ok" and r.scale == 1000
    assert r.points[0] == 0 and r.points[70] == 400 and r.points[100] == 700 and r.points[140] == 1000
    assert r.progress[70] == pytest.approx(0.4) and r.frames == list(range(141))
    assert r.extra["needs_review"] and len(r.events) == 2 and r.summary == "placed the cube"
    assert not s.call("read_progress", {})["ok"]  # finished


@pytest.mark.parametrize(
    ("outcome", "terminal", "valid"),
    [(True, 990, False), (True, 1000, True), (False, 1000, False), (False, 600, True)],
)
def test_outcome_label_constrains_the_terminal_value(outcome, terminal, valid):
    s = _to_progress(outcome=outcome)
    ok(s, "edit_progress_segments", segments=[_seg(0, 140, 0, terminal)])
    assert s.call("validate_progress", {})["ok"] is valid
    assert ("success" if outcome else "failure") in s.call("read_robot_instruction", {})["message"]


def test_calibration_and_progress_readback():
    s = _to_progress()
    ok(s, "edit_progress_segments", segments=[_seg(0, 140, 100, 500)])
    cal = ok(
        s,
        "calibrate_progress_curve",
        anchors=[{"frame": 0, "value": 0}, {"frame": 140, "value": 1000}],
        confidence=3,
        explanation="ends placed",
    )
    assert cal["data"]["scale"] == pytest.approx(2.5)
    back = ok(s, "read_progress", start=0, end=140, stride=70)["data"]
    assert back["frames"] == [0, 70, 140] and back["values"] == [0, 500, 1000]
    ok(s, "edit_progress_segments", segments=[_seg(80, 80, 900, 900)])
    summary = ok(s, "summarize_progress")["data"]
    assert {j["frame"] for j in summary["jumps"]} == {80, 81} and summary["terminal"] == 1000
    flat = s.call(
        "calibrate_progress_curve",
        {
            "anchors": [{"frame": 10, "value": 0}, {"frame": 10, "value": 9}],
            "confidence": 2,
            "explanation": "x",
        },
    )
    assert not flat["ok"]


def test_candidate_curve_is_audited_from_its_values():
    cand = [(0, 0.0), (140, 0.5)]
    s = open_session(trajectory(), candidate=cand)
    verify(s, propose(s))
    back = ok(s, "read_progress", start=0, end=140, stride=140)["data"]
    assert back["candidate"] == [0, 500] and back["values"] == [0, 500]
    ok(s, "validate_progress")  # a complete candidate is already a curve
    with pytest.raises(ValueError, match="floats in \\[0, 1\\]"):
        open_session(trajectory(), candidate=[2.0] * 141)


def test_turn_limit_marks_the_run_failed():
    s = full_session(settings=HarnessSettings(max_turns_per_stage=3))
    for _ in range(3):
        s.call("read_metadata", {})
    out = s.call("read_metadata", {})
    assert not out["ok"] and "more than 3 tool calls" in out["message"]
    r = s.result()
    assert r.status == "failed" and "more than 3" in r.error


def test_trace_holds_evidence_ids_not_pixels():
    s = full_session()
    inspect(s, 0, 10, 4, mode="clip", crop=[0.0, 0.0, 0.5, 0.5])
    out = s.call("inspect_visual", {"start": 0, "end": 10, "num_frames": 4, "crop": [0.0, 0.0, 0.5, 0.5]})
    assert out["media"][0].dtype == np.uint8 and out["data"]["frame_indices"] == [0, 3, 7, 10]
    assert all("media" not in str(t["data"].keys()) for t in s.trace)
    assert s.trace[-1]["data"]["evidence_id"] == "ev1"


def test_review_edge_cases_are_blocked_without_changes():
    s = full_session(n_frames=240)
    ev = inspect(s, 0, 239, 31)
    ids = ok(
        s,
        "add_observations",
        observations=[obs(0, 150, [ev]), obs(10, 20, [ev]), obs(30, 40, [ev]), obs(151, 239, [ev])],
    )["data"]["ids"]
    dup = s.call(
        "revise_observations", {"observations": [{"id": ids[0], "start": 40}, {"id": ids[0], "end": 10}]}
    )
    assert not dup["ok"] and "more than once" in dup["message"]
    assert s.state.timeline.items[ids[0]].span == (0, 150)
    overlaps = s.call("read_observations", {})["data"]["diagnostics"]["overlaps"]
    assert {tuple(o["ids"]) for o in overlaps} == {(ids[0], ids[1]), (ids[0], ids[2])}  # not only neighbours
    ok(s, "complete_stage")
    swallow = s.call(
        "merge_observations",
        {"ids": [ids[1], ids[3]], "description": "x", "evidence_ids": [ev], "confidence": 3},
    )
    assert (
        not swallow["ok"]
        and f"would swallow {ids[2]}" in swallow["message"]
        and len(s.state.timeline.items) == 4
    )
    # default window: 2% of 240 frames = 5; one 31-frame tile (stride 8) cannot confirm the events
    coarse = inspect(s, 0, 239, 31)
    assert not s.call("confirm_observations", {"ids": [ids[3]], "evidence_ids": [coarse]})["ok"]
    assert "evidence spans" in s.call("read_observations", {})["message"]


def test_pointwise_edit_needs_one_value_and_references_are_checked():
    s = _to_progress()
    out = s.call("edit_progress_segments", {"segments": [_seg(0, 0, 1000, 0)]})
    assert not out["ok"] and "one frame (0) with two values" in out["message"]
    with pytest.raises(ValueError, match="progress must be a number"):
        open_session(trajectory(), references=[{"kind": "text", "text": "done", "progress": "high"}])
    with pytest.raises(ValueError, match="needs a path"):
        open_session(trajectory(), references=[{"kind": "image"}])
    pairs = np.array([[0, 0.0], [140, 0.5]])
    s2 = open_session(trajectory(), candidate=pairs)
    assert s2.candidate_points[140] == 500 and s2.candidate_points[70] == 250
