"""``vlm=sim_oracle``: a scripted stand-in for the VLM (a TEST DOUBLE, not a model), for offline runs.

It plays the same tool calls a model would, through the real agent loop and harness, but decides them
from the simulator state recorded with the ManiSkill demo data (``privileged.*`` features), so the whole
ARS path (contexts, tool schemas, checks, retention, results) runs in the demo and in CI without a model.
Every output it touches says ``sim_oracle`` in its provenance; its curves are not ARS results.

Plan per stage (read from the tools offered): E inspects the whole video once and adds one observation
per run of constant grasp state; V inspects each observation with its neighbouring frames and confirms
it; P writes the privileged progress curve (``ars.scorers.privileged``) as segments every few frames,
validates, summarises and completes.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ars.data.trajectory import Trajectory
from ars.scorers.privileged import PrivilegedScorer
from ars.vlm.messages import image_part, tool_result_messages
from ars.vlm.reply import Reply, ToolCall

MODEL_NAME = "sim_oracle (scripted test double, not a VLM)"


def _events(grasped: np.ndarray, placed_end: bool) -> list[tuple[int, int, str]]:
    runs, start = [], 0
    for i in range(1, len(grasped) + 1):
        if i == len(grasped) or grasped[i] != grasped[start]:
            runs.append((start, i - 1, bool(grasped[start])))
            start = i
    out = []
    for k, (s, e, g) in enumerate(runs):
        if g:
            d = "the gripper holds the target object and moves it"
        elif k == 0:
            d = "the gripper approaches the target object"
        elif k == len(runs) - 1 and placed_end:
            d = "the object rests on the goal and the gripper retreats"
        else:
            d = "the object is not held (released or dropped)"
        out.append((s, e, d))
    return out


class SimOracleClient:
    """Implements the client interface of ``ars.agent.loop`` for one trajectory with privileged state."""

    def __init__(self, trajectory: Trajectory, segment_stride: int = 4) -> None:
        self.trajectory = trajectory
        self.stride = segment_stride
        self.queries: dict[str, int] = {}
        self._calls = 0
        self._plan: list[tuple[str, dict]] = []
        self._stage: str | None = None
        grasped = trajectory.feature("privileged.is_grasped")[:, 0] > 0.5
        placed = trajectory.feature("privileged.is_placed")[:, 0] > 0.5
        self.events = _events(grasped, bool(placed[-1]))
        self.points = [round(p * 1000) for p in PrivilegedScorer().score(trajectory).progress]

    # ----- client interface
    def image_part(self, image: Any) -> dict:
        return image_part(image)

    def tool_result_messages(self, call_id: str, text: str, images: list) -> list[dict]:
        return tool_result_messages(call_id, text, images, True)

    def usage(self) -> dict:
        zero = {"prompt_tokens": 0, "completion_tokens": 0}
        return {a: {"queries": n, **zero, "unreported": n} for a, n in self.queries.items()}

    async def aclose(self) -> None:
        return None

    async def chat(self, messages: list[dict], tools: list[dict] | None, agent: str = "primary") -> Reply:
        self.queries[agent] = self.queries.get(agent, 0) + 1
        names = {t["function"]["name"] for t in tools or []}
        stage = "P" if "edit_progress_segments" in names else "V" if "confirm_observations" in names else "E"
        results = _last_results(messages)
        name, args = self._next(stage, names, results)
        self._calls += 1
        call = ToolCall(f"oracle-{self._calls}", name, args, None, json.dumps(args))
        usage = {"prompt_tokens": 0, "completion_tokens": 0, "reported": False}
        return Reply("", None, [call], "tool_calls", usage, extra={"model": MODEL_NAME})

    # ----- the script
    def _next(self, stage: str, names: set[str], results: list[dict]) -> tuple[str, dict]:
        last = self.trajectory.last_frame
        if stage != self._stage:
            self._stage, self._evidence = stage, []
            if stage == "E":
                look = ("inspect_visual", {"start": 0, "end": last, "num_frames": 32})
                self._plan = [look] if "inspect_visual" in names else []
                self._plan.append(("add_observations", {}))
            elif stage == "V":
                self._plan = [("read_observations", {})]
            else:
                self._plan = [
                    ("edit_progress_segments", {"segments": self._segments()}),
                    ("validate_progress", {}),
                    ("write_summary", {"summary": self._summary(), "needs_review": False}),
                ]
            self._plan.append(("complete_stage", {}))
        for r in results:
            ev = r.get("evidence_id")
            if ev:
                self._evidence.append(ev)
            if stage == "V" and "observations" in r:
                self._plan = self._verify_plan(r["observations"]) + [("complete_stage", {})]
        name, args = self._plan.pop(0) if self._plan else ("complete_stage", {})
        if name == "add_observations":
            cite = self._evidence[-1:] or ["ev0"]
            args = {
                "observations": [
                    {"start": s, "end": e, "description": d, "evidence_ids": cite, "confidence": 5}
                    for s, e, d in self.events
                ]
            }
        if name == "confirm_observations":
            args = {**args, "evidence_ids": self._evidence[-1:]}
        return name, args

    def _verify_plan(self, observations: list[dict]) -> list[tuple[str, dict]]:
        last = self.trajectory.last_frame
        plan = []
        for o in observations:
            lo, hi = max(0, o["start"] - 2), min(last, o["end"] + 2)
            plan.append(("inspect_visual", {"start": lo, "end": hi, "num_frames": min(32, hi - lo + 1)}))
            plan.append(("confirm_observations", {"ids": [o["id"]]}))
        return plan

    def _segments(self) -> list[dict]:
        last = self.trajectory.last_frame
        cuts = sorted({0, last, *range(0, last, self.stride), *(s for s, _, _ in self.events)})
        segs = []
        for a, b in zip(cuts, cuts[1:], strict=False):
            segs.append(self._seg(a, b))
        return segs or [self._seg(0, 0)]

    def _seg(self, a: int, b: int) -> dict:
        return {
            "start": a,
            "end": b,
            "start_value": self.points[a],
            "end_value": self.points[b],
            "confidence": 5,
            "explanation": "simulator state (oracle)",
        }

    def _summary(self) -> str:
        return f"sim_oracle test double: privileged progress as segments; terminal {self.points[-1]} points"


def _last_results(messages: list[dict]) -> list[dict]:
    """Data dicts of the tool messages after the last assistant turn (the JSON line after the message)."""
    from ars.agent.loop import tool_result_data

    out: list[dict] = []
    for m in reversed(messages):
        if m.get("role") == "assistant":
            break
        if m.get("role") == "tool":
            out = tool_result_data(m) + out
    return out
