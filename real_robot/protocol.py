"""The evaluation protocol of one trial (pure): the operator's verdict and the telemetry monitor decide
the outcome (`app:realrobot-details`).

- A telemetry timeout (rotation time or torque past its limit) makes the trial a ``timeout`` whatever the
  operator says, except that the operator may still declare it ``aborted`` (an invalid trial, e.g. the
  screw feeder jammed), which keeps it out of the success rate; the telemetry reason goes into the note.
- Without a timeout the outcome is the human evaluator's verdict: no timeout never means success.
"""

from __future__ import annotations

from dataclasses import dataclass

VERDICT_WORDS = {
    "s": "success",
    "success": "success",
    "y": "success",
    "f": "failure",
    "fail": "failure",
    "failure": "failure",
    "n": "failure",
    "a": "aborted",
    "abort": "aborted",
    "aborted": "aborted",
    "t": "timeout",
    "timeout": "timeout",
}
VERDICT_HELP = (
    "s = success, f [reason] = failure, a [reason] = abort, t = timeout (text after the letter is kept)"
)


@dataclass(frozen=True)
class Verdict:
    outcome: str
    text: str | None = None


@dataclass(frozen=True)
class Decision:
    outcome: str
    decided_by: str
    reason: str | None
    note: str | None


def parse_verdict(line: str) -> Verdict | None:
    """``"f missed screw 2"`` -> Verdict("failure", "missed screw 2"); None when the first word is unknown."""
    word, _, rest = line.strip().partition(" ")
    outcome = VERDICT_WORDS.get(word.lower())
    if outcome is None:
        return None
    return Verdict(outcome, rest.strip() or None)


def decide(verdict: Verdict | None, timeout: str | None) -> Decision:
    """Combine the operator's verdict (None when not asked) with the monitor's timeout reason (or None)."""
    if timeout is not None:
        if verdict is not None and verdict.outcome == "aborted":
            return Decision("aborted", "operator", verdict.text, f"telemetry timeout: {timeout}")
        note = verdict.text if verdict is not None else None
        return Decision("timeout", "telemetry", timeout, note)
    if verdict is None:
        raise ValueError("no telemetry timeout and no operator verdict: success needs the human evaluator")
    if verdict.outcome == "success":
        return Decision("success", "operator", None, verdict.text)
    return Decision(verdict.outcome, "operator", verdict.text, None)
