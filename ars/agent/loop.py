"""Runs the ARS agents on a session: one conversation per reasoning context, tool calls executed by the
harness, media retention, per-agent usage. Works with any client that has ``async chat(messages, tools,
agent) -> Reply``, ``usage()``, ``tool_result_messages(call_id, text, images)`` and ``image_part(image)``
(``ars.vlm.client.VLMClient``, or the labelled ``sim_oracle`` test double).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from ars.agent import prompts
from ars.agent.media_retention import MediaSlot, retain
from ars.agent.session import Session
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import TrajectoryError
from ars.vlm.messages import assistant_message


@dataclass(frozen=True)
class LoopSettings:
    """keep_media: newest media items kept as images (older become stubs); max_queries: model requests per
    trajectory before the run fails; max_idle_replies: consecutive replies without a tool call allowed."""

    keep_media: int = 6
    max_queries: int = 150
    max_idle_replies: int = 3


class UsageTap:
    """Wraps a client shared by concurrent episodes and counts this episode's usage per agent from each
    reply's reported (or estimated) tokens."""

    def __init__(self, client: Any) -> None:
        self.client = client
        self._usage: dict[str, dict[str, int]] = {}

    async def chat(self, messages: list[dict], tools: list[dict] | None, agent: str = "primary") -> Any:
        reply = await self.client.chat(messages, tools, agent)
        u = self._usage.setdefault(
            agent, {"queries": 0, "prompt_tokens": 0, "completion_tokens": 0, "unreported": 0}
        )
        u["queries"] += 1
        u["prompt_tokens"] += int(reply.usage.get("prompt_tokens", 0))
        u["completion_tokens"] += int(reply.usage.get("completion_tokens", 0))
        u["unreported"] += not reply.usage.get("reported", True)
        return reply

    def usage(self) -> dict[str, dict[str, int]]:
        return {a: dict(u) for a, u in self._usage.items()}

    def image_part(self, image: Any) -> dict:
        return self.client.image_part(image)

    def tool_result_messages(self, call_id: str, text: str, images: list) -> list[dict]:
        return self.client.tool_result_messages(call_id, text, images)


def _context_stages(session: Session) -> list[str]:
    """The stages the context starting now will run (until the next fresh context)."""
    wf = session.state.workflow
    names = [s for s, _ in wf.stages]
    i = names.index(session.stage)
    out = [names[i]]
    for s in names[i + 1 :]:
        if s in wf.new_context:
            break
        out.append(s)
    return out


def _slot(st: Any, index: int, evidence_id: str | None) -> MediaSlot:
    item = st.evidence.items.get(evidence_id) if evidence_id else None
    return MediaSlot(index, evidence_id, item.frames if item else (), item.note if item else "")


def _tool_text(result: dict) -> str:
    data = result.get("data") or {}
    text = result["message"]
    return text + ("\n" + json.dumps(data, default=str) if data else "")


def tool_result_data(message: dict) -> list[dict]:
    """The data dicts a tool message carries: the JSON lines after its first line (``_tool_text``'s
    layout), read back by scripted test doubles that play the workflow. Text parts only; images skipped."""
    content = message.get("content")
    if not isinstance(content, str):
        content = "\n".join(p.get("text", "") for p in content or [] if p.get("type") == "text")
    out = []
    for line in content.splitlines()[1:]:
        try:
            data = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(data, dict):
            out.append(data)
    return out


async def run_session(session: Session, client: Any, settings: LoopSettings | None = None) -> EpisodeScore:
    """Drive ``session`` to completion (or failure) with ``client``; the score carries usage and trace."""
    s = settings or LoopSettings()
    client = client if isinstance(client, UsageTap) else UsageTap(client)
    st = session.state
    messages: list[dict] = []
    slots: list[MediaSlot] = []
    queries = idle = 0
    failure: str | None = None
    while session.stage != "done" and not session.failed:
        if session.take_context_start():
            stages = _context_stages(session)
            system = prompts.system_prompt(
                stages,
                st.outcome,
                bool(st.references),
                getattr(session, "candidate_points", None) is not None,
                "inspect_visual" not in st.workflow.without,
                st.settings.success_terminal,
                st.settings.failure_max_terminal,
            )
            try:
                opening = session.opening()
            except TrajectoryError as e:
                failure = f"the video cannot be decoded: {e}"
                break
            messages, slots = [{"role": "system", "content": system}], []
            refs = opening["references"]
            head = [{"type": "text", "text": opening["text"]}] + [client.image_part(m) for m in refs]
            messages.append({"role": "user", "content": head if refs else opening["text"]})
            if refs:
                slots.append(MediaSlot(1, None, pinned=True))  # references stay: they define the task
            if opening["media"]:
                item = st.evidence.items[session.video_id]
                parts = [{"type": "text", "text": f"Evidence {item.id}:"}]
                parts += [client.image_part(m) for m in opening["media"]]
                messages.append({"role": "user", "content": parts})
                slots.append(MediaSlot(len(messages) - 1, item.id, item.frames))
        if queries >= s.max_queries:
            failure = f"used {s.max_queries} model queries without finishing (stage {session.stage})"
            break
        queries += 1
        reply = await client.chat(
            retain(messages, slots, s.keep_media), session.tool_schemas(), session.agent
        )
        messages.append(assistant_message(reply))
        if not reply.tool_calls:
            idle += 1
            if idle > s.max_idle_replies:
                failure = f"{idle} replies in a row without a tool call (stage {session.stage})"
                break
            messages.append(
                {
                    "role": "user",
                    "content": "Continue by calling a tool; finish the stage with complete_stage.",
                }
            )
            continue
        idle = 0
        stage_before = session.stage
        later: list[tuple[dict, str | None]] = []  # media messages go after all tool results of the reply
        for call in reply.tool_calls:
            if session.stage != stage_before:  # decided under the previous stage's instructions
                result = {
                    "ok": False,
                    "message": f"not run: stage {stage_before} was completed earlier in this reply; "
                    f"the workflow is now in stage {session.stage}",
                    "data": {},
                }
            else:  # malformed JSON goes in as the raw string: the session answers, traces and counts it
                result = session.call(call.name, call.raw_arguments if call.error else call.arguments)
            images = result.get("media") or []
            ev = (result.get("data") or {}).get("evidence_id") if images else None
            new = client.tool_result_messages(call.id, _tool_text(result), images)
            messages.append(new[0])
            if images and len(new) == 1:
                slots.append(_slot(st, len(messages) - 1, ev))
            later += [(m, ev) for m in new[1:]]
        for m, ev in later:
            messages.append(m)
            slots.append(_slot(st, len(messages) - 1, ev))
        if session.stage not in (stage_before, "done") and session.stage not in st.workflow.new_context:
            messages.append({"role": "user", "content": prompts.stage_start(session.stage)})
    score = session.result()
    if failure and score.status == "ok":
        score = EpisodeScore.failed(score.episode_index, failure, {})
    elif failure:
        score.error = failure
    score.usage = client.usage()
    score.trace = session.trace
    return score
