"""The tool implementations: ``handler(state, arguments) -> Result``. Arguments are schema-checked before.

A blocked call changes nothing (batches are all-or-nothing) and says what is unmet and how to fix it.
"""

from __future__ import annotations

from collections.abc import Callable

from ars.harness import checks, media
from ars.harness.evidence import sample_frames
from ars.harness.state import Result, State, blocked
from ars.harness.timeline import Observation

Handler = Callable[[State, dict], Result]
HANDLERS: dict[str, Handler] = {}


def tool(name: str) -> Callable[[Handler], Handler]:
    def deco(fn: Handler) -> Handler:
        HANDLERS[name] = fn
        return fn

    return deco


def _frame_range(st: State, start: int, end: int, what: str) -> str | None:
    if not 0 <= start <= end <= st.last_frame:
        return f"{what} [{start}, {end}] must satisfy 0 <= start <= end <= {st.last_frame} (the last frame)"
    return None


def _outcome_text(st: State) -> str | None:
    return None if st.outcome is None else ("success" if st.outcome else "failure")


@tool("read_robot_instruction")
def read_robot_instruction(st: State, a: dict) -> Result:
    data = {"instruction": st.trajectory.instruction, "hints": st.hints or None, "outcome": _outcome_text(st)}
    lines = [f"Instruction: {st.trajectory.instruction}"]
    if st.hints:
        lines.append(f"Task-specific hints:\n{st.hints}")
    if st.outcome is not None:
        lines.append(f"Terminal outcome label: {data['outcome']}")
    if st.references:
        data["references"] = [
            {k: r.get(k) for k in ("kind", "label", "progress", "text") if r.get(k) is not None}
            for r in st.references
        ]
        lines.append(f"{len(st.references)} reference example(s) were shown at the start.")
    return Result(True, "\n".join(lines), data)


@tool("read_metadata")
def read_metadata(st: State, a: dict) -> Result:
    t = st.trajectory
    data = {
        "n_frames": t.n_frames,
        "first_frame": 0,
        "last_frame": t.last_frame,
        "height": t.size[0],
        "width": t.size[1],
        "fps": t.fps,
        "duration_s": round(t.n_frames / t.fps, 3),
        "indexing": "original frame indices 0..last_frame; intervals [start, end] include both ends",
    }
    return Result(True, ", ".join(f"{k}={v}" for k, v in data.items()), data)


@tool("inspect_visual")
def inspect_visual(st: State, a: dict) -> Result:
    s = st.settings
    start, end = a["start"], a["end"]
    problem = _frame_range(st, start, end, "interval")
    if problem:
        return blocked(problem)
    n = a.get("num_frames", s.default_inspect_frames)
    note = ""
    if n > s.max_inspect_frames:
        n, note = s.max_inspect_frames, f" (num_frames capped at {s.max_inspect_frames})"
    box = a.get("crop")
    if box is not None and not (box[0] < box[2] and box[1] < box[3]):
        return blocked(f"crop {box} needs x0 < x1 and y0 < y1 (normalised [x0, y0, x1, y1])")
    mode = a.get("mode", "tile")
    frames = sample_frames(start, end, n)
    pixels = media.crop(st.frames.frames_at(frames), tuple(box) if box else None)
    images = (
        [media.tile(pixels, frames, s.tile_max_side)]
        if mode == "tile"
        else media.clip(pixels, frames, s.clip_max_side)
    )
    item = st.evidence.add(frames, mode, st.stage, st.agent, tuple(box) if box else None)
    if a.get("note"):
        st.evidence.set_note(item.id, a["note"])
    return Result(
        True,
        f"{item.id}: {mode} of {len(frames)} frames from [{start}, {end}]{note}: frames {frames}",
        {"evidence_id": item.id, "frame_indices": frames, "mode": mode, "crop": box},
        images,
    )


@tool("read_observations")
def read_observations(st: State, a: dict) -> Result:
    obs = [o.to_dict() for o in st.timeline.ordered()]
    diag = st.timeline.diagnostics(st.last_frame)
    lines = [
        f"{o['id']} [{o['start']}, {o['end']}] conf {o['confidence']} "
        f"{'confirmed' if o['confirmed'] else 'unconfirmed'} evidence {o['evidence_ids']}: {o['description']}"
        for o in obs
    ] or ["(no observations yet)"]
    lines.append(f"missing frames: {diag['missing'] or 'none'}; overlaps: {len(diag['overlaps'])}")
    cited = sorted({e for o in obs for e in o["evidence_ids"]}, key=lambda e: int(e[2:]))
    spans = {e: list(st.evidence.items[e].span) for e in cited if e in st.evidence.items}
    if spans:
        lines.append("evidence spans: " + ", ".join(f"{e} {v}" for e, v in spans.items()))
    return Result(True, "\n".join(lines), {"observations": obs, "diagnostics": diag, "evidence_spans": spans})


def _observation_problem(st: State, label: str, start: int, end: int, evidence_ids: list[str]) -> str | None:
    problem = _frame_range(st, start, end, label)
    if problem:
        return problem
    unknown = st.evidence.unknown(evidence_ids)
    if unknown:
        return f"{label}: unknown evidence id(s) {unknown}; known: {list(st.evidence.items) or 'none'}"
    return checks.coverage_message(label, (start, end), st.evidence.get(evidence_ids))


@tool("add_observations")
def add_observations(st: State, a: dict) -> Result:
    items = a["observations"]
    problems = [
        p
        for i, o in enumerate(items)
        if (p := _observation_problem(st, f"observation {i}", o["start"], o["end"], o["evidence_ids"]))
    ]
    if problems:
        return blocked("nothing was added. " + " | ".join(problems))
    ids = []
    for o in items:
        obs = Observation(
            st.timeline.new_id(),
            o["start"],
            o["end"],
            o["description"].strip(),
            tuple(o["evidence_ids"]),
            o["confidence"],
            author=st.agent,
        )
        st.timeline.put(obs)
        ids.append(obs.id)
    missing = st.timeline.missing(st.last_frame)
    return Result(True, f"added {', '.join(ids)}; frames not yet covered: {missing or 'none'}", {"ids": ids})


@tool("revise_observations")
def revise_observations(st: State, a: dict) -> Result:
    items = a["observations"]
    ids = [o["id"] for o in items]
    unknown = st.timeline.unknown(ids)
    if unknown:
        return blocked(f"unknown observation id(s) {unknown}; call read_observations for the current ids")
    repeated = sorted({i for i in ids if ids.count(i) > 1})
    if repeated:
        return blocked(
            f"observation(s) {repeated} appear more than once; give each id once with all its changes"
        )
    plans, problems = [], []
    for o in items:
        old = st.timeline.items[o["id"]]
        changes = {k: o[k] for k in ("start", "end", "description", "confidence") if k in o}
        if "evidence_ids" in o:
            changes["evidence_ids"] = tuple(o["evidence_ids"])
        new_start, new_end = changes.get("start", old.start), changes.get("end", old.end)
        ev = list(changes.get("evidence_ids", old.evidence_ids))
        p = _observation_problem(st, o["id"], new_start, new_end, ev)
        if p:
            problems.append(p)
        plans.append((o["id"], changes))
    if problems:
        return blocked("nothing was revised. " + " | ".join(problems))
    for obs_id, changes in plans:
        if "description" in changes:
            changes["description"] = changes["description"].strip()
        st.timeline.revise(obs_id, st.agent, **changes)
    ids = [i for i, _ in plans]
    return Result(
        True,
        f"revised {', '.join(ids)} (confirmation reset); frames not covered: "
        f"{st.timeline.missing(st.last_frame) or 'none'}",
        {"ids": ids},
    )


@tool("merge_observations")
def merge_observations(st: State, a: dict) -> Result:
    ids = list(dict.fromkeys(a["ids"]))
    unknown = st.timeline.unknown(ids)
    if unknown or len(ids) < 2:
        return blocked(f"merge needs at least two known observation ids; unknown: {unknown or 'none'}")
    olds = [st.timeline.items[i] for i in ids]
    start, end = min(o.start for o in olds), max(o.end for o in olds)
    inside = [o.id for o in st.timeline.ordered() if o.id not in ids and o.start >= start and o.end <= end]
    if inside:
        return blocked(
            f"merging {', '.join(ids)} into [{start}, {end}] would swallow {', '.join(inside)}, which "
            "lies between "
            "them; merge only neighbouring events (include those ids or revise them first)"
        )
    p = _observation_problem(st, "merged observation", start, end, a["evidence_ids"])
    if p:
        return blocked("nothing was merged. " + p)
    new = Observation(
        st.timeline.new_id(),
        start,
        end,
        a["description"].strip(),
        tuple(a["evidence_ids"]),
        a["confidence"],
        author=st.agent,
    )
    st.timeline.remove(ids)
    st.timeline.put(new)
    return Result(
        True, f"merged {', '.join(ids)} into {new.id} [{start}, {end}] (unconfirmed)", {"ids": [new.id]}
    )


@tool("confirm_observations")
def confirm_observations(st: State, a: dict) -> Result:
    ids = list(dict.fromkeys(a["ids"]))
    unknown = st.timeline.unknown(ids)
    if unknown:
        return blocked(f"unknown observation id(s) {unknown}; call read_observations for the current ids")
    bad_ev = st.evidence.unknown(a["evidence_ids"])
    if bad_ev:
        return blocked(f"unknown evidence id(s) {bad_ev}")
    cited = st.evidence.get(a["evidence_ids"])
    problems = []
    for i in ids:
        obs = st.timeline.items[i]
        unmet = checks.confirmation_unmet(
            obs.span, cited, st.last_frame, st.settings.window(st.trajectory.n_frames)
        )
        if unmet:
            problems.append(f"{i} [{obs.start}, {obs.end}]: " + "; ".join(unmet))
    if problems:
        return blocked(
            "nothing was confirmed. "
            + " | ".join(problems)
            + ". Inspect the event and its neighbouring frames (inspect_visual) and cite those items."
        )
    for i in ids:
        o = st.timeline.items[i]
        st.timeline.put(
            Observation(**{**o.__dict__, "confirmed": True, "confirmed_with": tuple(a["evidence_ids"])})
        )
    left = st.timeline.unconfirmed()
    return Result(True, f"confirmed {', '.join(ids)}; still unconfirmed: {left or 'none'}", {"ids": ids})
