"""Why a scoring run stops: each error names the cause, what was kept and what to do next.

``train.py`` and ``python -m ars.score`` print the message and exit with status 2.
"""

from __future__ import annotations

from ars.common.errors import ArsError


class ScoringError(ArsError, RuntimeError):
    """A scoring run that cannot go on; finished episodes are in the score cache."""


class EndpointCheckFailed(ScoringError):
    """The quick endpoint check before a batch failed (unreachable, unauthorised, wrong model, ...)."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__(
            "the VLM endpoint check before scoring failed, nothing was scored:\n  "
            + "\n  ".join(problems)
            + "\n(python -m ars.preflight vlm=... runs the full check; "
            "curation.endpoint_check=none skips this one)"
        )


class ScoringStopped(ScoringError):
    """Every endpoint was taken out of rotation during the batch."""

    def __init__(self, why: str, scored: int, failed: int, left: int) -> None:
        self.why, self.scored, self.failed, self.left = why, scored, failed, left
        super().__init__(
            f"scoring stopped: no VLM endpoint left in rotation ({why}). {scored} episode(s) are scored "
            f"and kept in the score cache, {failed} failed, {left} not run; fix the server and rerun the "
            "same command to go on (failed ones are retried)"
        )


class CurationIncomplete(ScoringError):
    """Too few episodes were scored to train on the curation."""

    def __init__(self, scored: int, total: int, minimum: float, reasons: list[tuple[str, int]]) -> None:
        self.scored, self.total, self.minimum, self.reasons = scored, total, minimum, reasons
        top = "; ".join(f"{n}x {why}" for why, n in reasons) or "none recorded"
        super().__init__(
            f"only {scored} of {total} episodes were scored ({100 * scored / max(total, 1):.1f}% < "
            f"curation.min_completion={minimum:g}); not curating on them. Top failure reasons: {top}. "
            "Rerun to retry the failed ones (curation.retry_failed=true also retries those out of runs), "
            "or lower curation.min_completion"
        )
