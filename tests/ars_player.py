"""TEST DOUBLE: answers of an OpenAI-compatible server that play the ARS tool workflow, and a fault mix.

Not a model. :func:`ars_reply` decides the next tool call from the request alone (the tools offered, the
stage prompt, the calls already made in the stage and their results), so many episodes can be scored
concurrently against one loopback server without any per-episode state: stage E inspects the video and
proposes one observation over all frames, V reads, inspects and confirms each observation, P writes a
straight 0 -> 1000 curve, validates, summarises and completes. Its curves are scripted, not ARS results.

:class:`FaultMix` wraps it with the failures a real server or model produces, on a fixed schedule of the
request count (so every run sees the same mix): 500s, 429 and 503 with Retry-After, connection resets,
replies slower than the client's timeout, malformed tool-call arguments, unknown tools, text-only replies,
and agents that never finish (episodes of ``never_finish_frames`` frames keep inspecting forever).
"""

from __future__ import annotations

import re
import threading
from typing import Any

from loopback_server import Scripted, completion, error, request_text

from ars.agent.loop import tool_result_data

_FRAMES = re.compile(r"Video: (\d+) frames \(0\.\.(\d+)\)")


def _text(content: Any) -> str:
    if isinstance(content, str):
        return content
    return "\n".join(
        p.get("text", "") for p in content or [] if isinstance(p, dict) and p.get("type") == "text"
    )


def _stage(names: set[str]) -> str:
    return "P" if "edit_progress_segments" in names else "V" if "confirm_observations" in names else "E"


def _since_stage(messages: list[dict], stage: str) -> list[dict]:
    """The messages after the latest prompt of ``stage`` (a stage may share its context with the last)."""
    for marker in (f"Stage {stage} begins", f"Stage {stage},"):
        for i in range(len(messages) - 1, -1, -1):
            m = messages[i]
            if m.get("role") in ("user", "system") and marker in _text(m.get("content")):
                return messages[i + 1 :]
    return messages


def _calls_and_results(after: list[dict]) -> tuple[list[str], list[dict]]:
    made, results = [], []
    for m in after:
        if m.get("role") == "assistant":
            made += [c["function"]["name"] for c in m.get("tool_calls") or []]
        elif m.get("role") == "tool":
            results += tool_result_data(m)
    return made, results


def frames_of(body: dict[str, Any]) -> tuple[int, int]:
    """(frames, last frame) of the episode a request is about, read from the opening's metadata line."""
    m = _FRAMES.search(request_text(body))
    if m is None:
        raise ValueError("no 'Video: N frames (0..L)' line in the request")
    return int(m.group(1)), int(m.group(2))


def next_call(body: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """The tool call the player makes for this request."""
    names = {t["function"]["name"] for t in body.get("tools") or []}
    stage = _stage(names)
    _, last = frames_of(body)
    made, results = _calls_and_results(_since_stage(body["messages"], stage))
    evidence = [r["evidence_id"] for r in results if r.get("evidence_id")]
    if stage == "E":
        if "inspect_visual" in names and "inspect_visual" not in made:
            return "inspect_visual", {"start": 0, "end": last, "num_frames": min(16, last + 1)}
        if "add_observations" not in made:
            obs = {"start": 0, "end": last, "description": "the robot works on the task", "confidence": 4}
            return "add_observations", {"observations": [{**obs, "evidence_ids": evidence[-1:] or ["ev0"]}]}
        return "complete_stage", {}
    if stage == "V":
        if "read_observations" not in made:
            return "read_observations", {}
        observations = next((r["observations"] for r in reversed(results) if "observations" in r), [])
        step = len(made) - 1 - made.index("read_observations")
        if step < 2 * len(observations):
            o = observations[step // 2]
            if step % 2 == 0:
                lo, hi = max(0, o["start"] - 2), min(last, o["end"] + 2)
                return "inspect_visual", {"start": lo, "end": hi, "num_frames": min(16, hi - lo + 1)}
            return "confirm_observations", {"ids": [o["id"]], "evidence_ids": evidence[-1:]}
        return "complete_stage", {}
    plan = [
        ("edit_progress_segments", {"segments": [_segment(0, last, 0, 1000)]}),
        ("validate_progress", {}),
        ("write_summary", {"summary": "scripted test double: a straight curve", "needs_review": False}),
    ]
    return plan[len(made)] if len(made) < len(plan) else ("complete_stage", {})


def _segment(a: int, b: int, v0: int, v1: int) -> dict[str, Any]:
    return {"start": a, "end": b, "start_value": v0, "end_value": v1, "confidence": 4, "explanation": "test"}


def ars_reply(body: dict[str, Any]) -> Scripted:
    """A loopback ``default`` entry: the player's next call as a chat completion (the batch's quick
    endpoint check, a tiny completion without tools, gets "ok")."""
    if not body.get("tools") and "Video:" not in request_text(body):
        return completion("ok")
    name, args = next_call(body)
    return completion(tool_calls=[(name, args)])


class FaultMix:
    """A loopback ``default`` entry: :func:`ars_reply` with failures on a fixed schedule (see module doc).

    ``slow_s``: how long a too-slow reply waits (set it above the client's ``timeout_s``);
    ``retry_after``: the Retry-After a 429/503 sends. ``counts`` tallies what was injected."""

    def __init__(
        self, slow_s: float, retry_after: float = 5.0, never_finish_frames: int | None = None
    ) -> None:
        self.slow_s, self.retry_after, self.never_finish = slow_s, retry_after, never_finish_frames
        self.n = 0
        self.counts: dict[str, int] = {}
        self._lock = threading.Lock()

    def _count(self, kind: str) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1

    def __call__(self, body: dict[str, Any]) -> Scripted:
        with self._lock:
            self.n += 1
            n = self.n
        if not body.get("tools") and "Video:" not in request_text(body):  # the quick endpoint check
            return completion("ok")
        kind, reply = self._pick(n, body)
        with self._lock:
            self._count(kind)
        return reply

    def _pick(self, n: int, body: dict[str, Any]) -> tuple[str, Scripted]:
        frames, last = frames_of(body)
        if frames == self.never_finish:
            return "never finishing", completion(tool_calls=[("inspect_visual", {"start": 0, "end": last})])
        schedule = (
            (29, 3, "500", lambda: error(500, "loopback: internal error")),
            (29, 6, "429", lambda: error(429, "loopback: slow down", retry_after=self.retry_after)),
            (29, 9, "503", lambda: error(503, "loopback: overloaded", retry_after=self.retry_after)),
            (29, 12, "reset", lambda: Scripted(reset=True)),
            (29, 15, "slow", lambda: Scripted(delay_s=self.slow_s, body=ars_reply(body).body)),
            (
                29,
                18,
                "malformed arguments",
                lambda: completion(tool_calls=[("inspect_visual", '{"start": ')]),
            ),
            (29, 21, "unknown tool", lambda: completion(tool_calls=[("teleport_robot", {"to": "goal"})])),
            (29, 24, "text only", lambda: completion("The robot seems to do fine.")),
        )
        for period, phase, kind, make in schedule:
            if n % period == phase:
                return kind, make()
        return "ok", ars_reply(body)
