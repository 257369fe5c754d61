"""Prompts of the VLM baselines (GVL-style single prompt, TOPReward), in our own words.

Every baseline gets the task hints ARS gets (`app:task-instruction-clarifications`): appended to the
instruction under the heading "Task-specific hints:". A ``*_VERSION`` is part of the scorer's provenance
(the score-cache key): edit a prompt, bump its version.
"""

from __future__ import annotations

GVL_VERSION = "gvl-prompt-1"
TOPREWARD_VERSION = "topreward-prompt-1"

GVL_SYSTEM = (
    "You judge how much of a robot manipulation task has been completed, looking at still frames taken "
    "from one video of the robot."
)

GVL_INTRO = """{task}

Below are {n} frames from one episode of this task, each introduced by its label (Frame 1 to Frame {n}).
Frame 1 is the first frame of the episode, the scene before the robot has done anything: it is the
reference for 0% completion. {order}
For each of Frame 2 to Frame {n}, estimate the percentage of the task that is complete in that frame, from
0 (nothing of the task done yet) to 100 (the task fully done). Give partial credit for steps of the task
that are finished, and judge each frame by what it shows compared with the reference."""

GVL_ORDER = {
    "chronological": "Frames 2 to {n} follow in the order they were recorded.",
    "shuffled": "Frames 2 to {n} are in random order, not in the order they were recorded: their labels "
    "say nothing about time, so judge every frame on its own.",
}

GVL_ANSWER = """Reply with one line for each of Frame 2 to Frame {n}, in label order, written as
Frame <label>: <percent>%
for example "Frame 2: 35%". Write no other text."""

GVL_REFERENCE_LABEL = "Frame 1 (reference, 0%):"
GVL_LABEL = "Frame {label}:"

TOPREWARD_INTRO = """A robot was given this task.
{task}

The images below are frames of a video of the robot, in the order they were recorded, from the start of
the episode up to the current moment."""

TOPREWARD_QUESTION = (
    "Question: at the last frame shown, has the robot completed the task? Answer with a single word, "
    "True or False."
)


def task_text(instruction: str, hints: str = "") -> str:
    """``Task: <instruction>`` plus the task-hints block when there are hints (``hints`` is the text
    ``ars.scorers.task_hints.load_hints`` gives for this instruction: one ``- hint`` per line)."""
    text = f"Task: {instruction.strip()}"
    if hints and hints.strip():
        text += f"\nTask-specific hints:\n{hints.strip()}"
    return text
