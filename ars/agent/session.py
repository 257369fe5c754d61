"""One ARS run on one trajectory, driveable without a model: ``open_session(...).call(tool, arguments)``.

The session owns the harness state, exposes the current stage's tools (``tab:ars-tool-set`` minus what the
workflow leaves out), checks arguments against the schemas, runs the tool and records a trace (evidence
ids, never image bytes). It never raises for a bad call: unknown tools, wrong-stage tools and malformed
arguments come back as ``{"ok": False, "message": ...}``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory, TrajectoryError
from ars.harness import media, progress_tools  # noqa: F401 - registers the progress tools
from ars.harness.arguments import problem
from ars.harness.evidence import sample_frames
from ars.harness.frame_cache import DEFAULT_MAX_BYTES, FrameCache
from ars.harness.handlers import HANDLERS
from ars.harness.progress import SCALE, ProgressCurve, candidate_points
from ars.harness.settings import HarnessSettings
from ars.harness.state import State
from ars.harness.tools import STAGES, TOOLS, openai_schema
from ars.harness.workflows import get_workflow

log = logging.getLogger("ars.session")
ReferenceLoader = Callable[[dict], list[np.ndarray]]


class Session:
    def __init__(self, state: State, reference_loader: ReferenceLoader | None = None) -> None:
        self.state = state
        self.trace: list[dict] = []
        self._load_reference = reference_loader
        self._context_start = True  # the caller should open a new conversation
        self.video_id: str | None = None
        if self.state.stage == "E":
            self._initial_video()

    # ----- what the agent loop reads
    @property
    def stage(self) -> str:
        return self.state.stage

    @property
    def agent(self) -> str:
        return self.state.agent

    @property
    def failed(self) -> str | None:
        return self.state.failed

    def take_context_start(self) -> bool:
        """True once at the start and once after entering a stage that begins a fresh context."""
        start, self._context_start = self._context_start, False
        return start

    def tool_names(self) -> list[str]:
        if self.stage == "done":
            return []
        return [
            t for t, stages in STAGES.items() if self.stage in stages and t not in self.state.workflow.without
        ]

    def tool_schemas(self) -> list[dict]:
        return [openai_schema(t) for t in self.tool_names()]

    # ----- calls
    def call(self, name: str, arguments: Any = None) -> dict:
        st = self.state
        stage = st.stage
        entry = {"stage": stage, "agent": st.agent, "tool": name, "arguments": arguments}
        out = self._call(name, arguments)
        entry.update(ok=out["ok"], message=out["message"], data=_traceable(out.get("data", {})))
        self.trace.append(entry)
        return out

    def _call(self, name: str, arguments: Any) -> dict:
        st = self.state
        if st.failed:
            return {"ok": False, "message": f"the run has failed: {st.failed}", "data": {}}
        if st.stage == "done":
            return {"ok": False, "message": "the workflow is finished; nothing more to do", "data": {}}
        st.turns[st.stage] = st.turns.get(st.stage, 0) + 1
        if st.turns[st.stage] > st.settings.max_turns_per_stage:
            st.failed = f"stage {st.stage} used more than {st.settings.max_turns_per_stage} tool calls"
            return {"ok": False, "message": f"the run has failed: {st.failed}", "data": {}}
        available = self.tool_names()
        if name not in TOOLS or name in st.workflow.without:
            return {
                "ok": False,
                "message": f"unknown tool {name!r}; available now: {', '.join(available)}",
                "data": {},
            }
        if name not in available:
            return {
                "ok": False,
                "message": f"{name} is not available in stage {st.stage} (only in {'/'.join(STAGES[name])}); "
                f"available now: {', '.join(available)}",
                "data": {},
            }
        if arguments is None:
            arguments = {}
        if isinstance(arguments, str):
            try:
                arguments = json.loads(arguments or "{}")
            except json.JSONDecodeError as e:
                return {
                    "ok": False,
                    "message": f"arguments are not valid JSON ({e}); send a JSON object",
                    "data": {},
                }
        bad = problem(arguments, TOOLS[name]["parameters"])
        if bad:
            return {"ok": False, "message": f"malformed arguments for {name}: {bad}", "data": {}}
        before = st.stage
        try:
            res = HANDLERS[name](st, arguments).to_dict()
        except TrajectoryError as e:  # e.g. a frame that cannot be decoded: the run cannot go on
            st.failed = f"{name}: {e}"
            return {"ok": False, "message": f"the run has failed: {st.failed}", "data": {}}
        except Exception as e:  # noqa: BLE001 - a tool bug must not crash a batch; the agent is told
            log.exception("tool %s raised", name)
            return {"ok": False, "message": f"{name} could not run ({type(e).__name__}: {e})", "data": {}}
        if st.stage != before and st.stage in st.workflow.new_context:
            self._context_start = True
        if st.stage == "P" and st.curve is None:
            st.curve = ProgressCurve(st.trajectory.n_frames, self._candidate)
        return res

    # ----- context contents
    def _initial_video(self) -> None:
        st = self.state
        n = st.trajectory.n_frames
        cap = st.settings.initial_video_max_frames
        if n <= cap:
            frames = list(range(n))
        elif "inspect_visual" in st.workflow.without:
            frames = sample_frames(0, n - 1, cap)
        else:
            self.video_id = None
            return
        self.video_id = st.evidence.add(frames, "video", "E", st.agent).id

    def opening(self) -> dict:
        """The start of a context: ``text`` (instruction, metadata, auxiliary context, and for a fresh
        verification context the proposed timeline with its evidence spans), ``references`` (uint8 images
        of the reference examples, in order) and ``media`` (proposal: the video frames of evidence
        ``ev0``; empty otherwise). Raises TrajectoryError when the video cannot be decoded."""
        st = self.state
        t = st.trajectory
        lines = [
            f"Instruction: {t.instruction}",
            f"Video: {t.n_frames} frames (0..{t.last_frame}), {t.size[1]}x{t.size[0]} pixels, {t.fps:g} fps.",
        ]
        if st.hints:
            lines.append(f"Task-specific hints:\n{st.hints}")
        if st.outcome is not None:
            lines.append(f"Terminal outcome label: {'success' if st.outcome else 'failure'}.")
        refs: list[np.ndarray] = []
        for i, r in enumerate(st.references):
            desc = f"Reference {i + 1} ({r.get('kind')}, {r.get('label') or 'unlabelled'}"
            desc += f", progress {float(r['progress']):.2f})" if r.get("progress") is not None else ")"
            if r.get("text"):
                desc += f": {r['text']}"
            if r.get("kind") in ("image", "clip") and self._load_reference is not None:
                ref_media = self._load_reference(r)
                desc += f" [{len(ref_media)} image(s) follow]"
                refs.extend(ref_media)
            lines.append(desc)
        frames: list[np.ndarray] = []
        if st.stage == "E":
            vid = self.video_id
            if vid is not None:
                item = st.evidence.items[vid]
                whole = len(item.frames) == t.n_frames
                what = "every frame of the video" if whole else f"{len(item.frames)} evenly spaced frames"
                lines.append(f"Evidence {vid} follows: {what}, frames {list(item.frames)}.")
                frames = media.clip(
                    st.frames.frames_at(list(item.frames)), list(item.frames), st.settings.clip_max_side
                )
            else:
                lines.append(
                    "The video is too long to show at once: inspect it in segments with inspect_visual."
                )
        elif st.stage == "V":
            lines.append("Proposed timeline (provisional; its evidence cannot confirm events):")
            for o in st.timeline.ordered():
                spans = ", ".join(f"{e} {list(st.evidence.items[e].span)}" for e in o.evidence_ids)
                lines.append(
                    f"- {o.id} [{o.start}, {o.end}] confidence {o.confidence}: {o.description} ({spans})"
                )
        return {"text": "\n".join(lines), "references": refs, "media": frames}

    # ----- result
    @property
    def _candidate(self) -> list[int] | None:
        return getattr(self, "candidate_points", None)

    def result(self) -> EpisodeScore:
        st = self.state
        idx = st.trajectory.key.index
        if st.failed or st.stage != "done":
            reason = st.failed or f"the workflow stopped in stage {st.stage}"
            return EpisodeScore.failed(idx, reason, {})
        pts = [int(v) for v in st.curve.values]
        return EpisodeScore(
            idx,
            list(range(len(pts))),
            [v / SCALE for v in pts],
            points=pts,
            scale=SCALE,
            events=[o.to_dict() for o in st.timeline.ordered()],
            summary=st.summary or "",
            extra={"needs_review": st.needs_review, "edits": [e.to_dict() for e in st.curve.edits]},
        )


def _traceable(data: dict) -> dict:
    return {k: v for k, v in data.items() if k != "media"}


def open_session(
    trajectory: Trajectory,
    workflow: str = "full",
    outcome: bool | None = None,
    references: Sequence[dict] | None = None,
    candidate: Sequence | None = None,
    hints: str = "",
    settings: HarnessSettings | None = None,
    reference_loader: ReferenceLoader | None = None,
    frame_cache_bytes: int = DEFAULT_MAX_BYTES,
) -> Session:
    """A session at stage E. ``outcome`` True/False/None; ``references`` dicts ``{kind: image|clip|text,
    path or text, label: positive|negative|None, progress: float|None}``; ``candidate`` T+1 floats in
    [0, 1] or (frame, value) pairs, audited in stage P (the curve starts from it). ``frame_cache_bytes``
    bounds the decoded frames the session keeps between tool calls (bytes; 0 keeps none); it changes
    speed and memory only, never a result."""
    wf = get_workflow(workflow)
    refs = [dict(r) for r in (references or [])]
    for i, r in enumerate(refs):
        if r.get("kind") not in ("image", "clip", "text"):
            raise ValueError(f"reference {i}: kind must be image, clip or text, got {r.get('kind')!r}")
        if r.get("label") not in (None, "positive", "negative"):
            raise ValueError(
                f"reference {i}: label must be positive, negative or null, got {r.get('label')!r}"
            )
        prog = r.get("progress")
        if prog is not None and (
            isinstance(prog, bool) or not isinstance(prog, int | float) or not 0 <= prog <= 1
        ):
            raise ValueError(f"reference {i}: progress must be a number in [0, 1] or null, got {prog!r}")
        if r["kind"] == "text" and not str(r.get("text") or "").strip():
            raise ValueError(f"reference {i}: a text reference needs text")
        if r["kind"] != "text" and not r.get("path"):
            raise ValueError(f"reference {i}: an {r['kind']} reference needs a path")
    state = State(
        trajectory,
        wf,
        settings or HarnessSettings(),
        outcome,
        refs,
        hints,
        stage=wf.stages[0][0],
        frame_cache=FrameCache(trajectory.frames_at, frame_cache_bytes),
    )
    session = Session(state, reference_loader)
    if candidate is not None:
        session.candidate_points = candidate_points(candidate, trajectory.n_frames)
    return session
