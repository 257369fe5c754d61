"""The ARS workflows (``sec:ablations``, ``app:workflow-ablations``) as data, with a failing registry.

A workflow is the ordered stages, the agent that runs each, where a new reasoning context starts, and the
tools it leaves out. ``full``: the proposal subagent (E) in its own context, then the primary agent (V, P)
in a fresh context that gets the instruction, metadata and proposed timeline, not the subagent's history.
``single_context``: the same stages and checks, all by the primary agent in one context.
``no_verification``: proposal then progress in one context, with inspection.
``no_inspection_no_verification``: the same without ``inspect_visual`` (only the video shown at the start).
"""

from __future__ import annotations

from dataclasses import dataclass

from ars.common.errors import ArsError


@dataclass(frozen=True)
class Workflow:
    name: str
    stages: tuple[tuple[str, str], ...]  # (stage, agent) in order
    new_context: tuple[str, ...] = ()  # stages that start a fresh conversation
    without: tuple[str, ...] = ()  # tools not offered

    def agent(self, stage: str) -> str:
        return dict(self.stages)[stage]

    def next_stage(self, stage: str) -> str:
        names = [s for s, _ in self.stages]
        i = names.index(stage)
        return names[i + 1] if i + 1 < len(names) else "done"


WORKFLOWS: dict[str, Workflow] = {
    w.name: w
    for w in (
        Workflow("full", (("E", "subagent"), ("V", "primary"), ("P", "primary")), new_context=("V",)),
        Workflow("single_context", (("E", "primary"), ("V", "primary"), ("P", "primary"))),
        Workflow("no_verification", (("E", "primary"), ("P", "primary"))),
        Workflow(
            "no_inspection_no_verification", (("E", "primary"), ("P", "primary")), without=("inspect_visual",)
        ),
    )
}


class UnknownWorkflow(ArsError, ValueError):
    pass


def get_workflow(name: str) -> Workflow:
    if name not in WORKFLOWS:
        raise UnknownWorkflow(f"unknown ARS workflow {name!r}; known workflows: {', '.join(WORKFLOWS)}")
    return WORKFLOWS[name]
