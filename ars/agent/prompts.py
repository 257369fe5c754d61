"""System and stage prompts of the ARS agents, in our own words, covering every instruction group of
``tab:ars-prompt-summaries``: shared, proposal, verification, progress, candidate-curve auditing and
auxiliary context. ``PROMPT_VERSION`` is part of the score provenance: edit a prompt, bump it.
"""

from __future__ import annotations

PROMPT_VERSION = "ars-prompts-2"

SHARED = """You analyse a video of a robot attempting a task and record what happened through tools.
- Base every visual claim on media you have inspected in this run; cite the evidence ids.
- Read the task instruction to find the objects that matter and the goal relations between them.
- Describe visible changes of state (contact, grasp, lift, transport, placement, release, drops, pauses),
  and place them in time with the original frame indices shown on the media (0 is the first frame).
{inspect}
- Give each claim a confidence from 1 (very uncertain) to 5 (very confident) that reflects how clearly
  the evidence shows it, and keep explanations short and concrete.
- A blocked tool call tells you what is missing; fix exactly that and retry."""

PROPOSAL = """Stage E, event proposal. Build a timeline of observations (events) that covers every frame
of the trajectory, from the first to the last. Start and end events where the task state changes:
preparation and approach, gaining control of an object, sustained manipulation, completion, recovery
after a mistake, and stretches with no progress. Each observation needs its interval, a description,
the evidence ids whose frames cover the whole interval, and a confidence. Then call complete_stage;
if frames are still uncovered it lists them."""

VERIFICATION = """Stage V, verification. The proposed observations are claims to check, not facts. For
each one, inspect the video yourself (evidence from the proposal stage does not count): look inside the
event and just before its start and just after its end to judge the boundaries. Revise descriptions,
intervals or confidence where the video disagrees, split an event by revising it and adding another, and
merge events that are one continuous phase. Every observation, including revised ones, must be confirmed
with confirm_observations citing your verification evidence before complete_stage succeeds."""

PROGRESS = """Stage P, progress estimation. Write a progress value in integer points from 0 (nothing
achieved) to 1000 (task complete) for every frame, using edit_progress_segments. For a task with
several steps, infer the subgoals and score the share of them achieved so far, including partial
achievement. Give little credit for useful preparation, raise progress where a verified achievement
happens and gradually during steady advancement, hold it flat while a state is preserved and lower it
where things get worse (a drop, an undone step). When a later frame proves an earlier event (a grasp
proven by the lift), credit it at the event's boundary. Keep real partial progress in failed attempts.
Check the curve with read_progress and summarize_progress (it flags jumps) against the evidence, then
validate_progress, write_summary (judgment, the evidence it rests on, your edits, whether a person
should review it) and complete_stage, in that order. An edit after validation requires both again."""

AUDIT = """The current curve starts as a candidate written by another reward model. Treat it as a
claim: look where it rises, where it falls and where it ends, compare that with what the video shows,
keep the parts the evidence backs and rewrite the rest."""

NO_CANDIDATE = "No candidate curve is given: write progress values for the whole trajectory."

OUTCOME = """A terminal outcome label is given. Use it to decide whether the task was completed at the
end (success: the final frame is {success}; failure: at most {failure}), but place events in time from
what the video shows, not from the label."""

INSPECT = """- When a closer look could change your judgment, call inspect_visual on a focused frame interval,
  with denser sampling or a crop around the gripper and the objects."""
NO_INSPECT = """- inspect_visual is not available in this run: work from the frames shown at the start."""

REFERENCES = """Reference examples are shown before the video. Use them to understand what task states
and goal relations look like. A reference's progress value applies only when the same state is visible
in this trajectory."""

STAGE_PROMPTS = {"E": PROPOSAL, "V": VERIFICATION, "P": PROGRESS}


def system_prompt(
    stages: list[str],
    outcome: bool | None,
    has_references: bool,
    has_candidate: bool,
    inspection: bool,
    success_terminal: int = 1000,
    failure_max_terminal: int = 999,
) -> str:
    """The system prompt of one reasoning context that runs ``stages`` (e.g. ["E"], ["V", "P"])."""
    parts = [SHARED.format(inspect=INSPECT if inspection else NO_INSPECT)]
    parts += [STAGE_PROMPTS[s] for s in stages]
    if "P" in stages:
        parts.append(AUDIT if has_candidate else NO_CANDIDATE)
    if outcome is not None:
        parts.append(OUTCOME.format(success=success_terminal, failure=failure_max_terminal))
    if has_references:
        parts.append(REFERENCES)
    return "\n\n".join(parts)


def stage_start(stage: str) -> str:
    """The user message that announces a stage inside a continuing context (its instructions are
    already in the system prompt)."""
    return f"Stage {stage} begins: follow the stage {stage} instructions above. Available tools have changed."
