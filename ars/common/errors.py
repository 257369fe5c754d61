"""The one base of every named error the project raises for a user's mistake or a missing part.

Each named error derives from :class:`ArsError` and keeps the builtin it always had (``ValueError``,
``RuntimeError``, ``KeyError``), so ``except ValueError`` callers and tests keep working. Entry points
(``train.py``, every ``python -m`` / ``ars-*`` command) catch ``ArsError`` once and print its message, which
names the problem and the fix; any other exception is a bug and keeps its traceback.

Control-flow signals that never reach a user (``sim_eval.mismatch.simulate.Rejected``, the acceptance
run's ``Failed`` / ``Skipped`` outcomes) are not errors and do not derive from it.
"""

from __future__ import annotations


class ArsError(Exception):
    """A named, user-facing error: its message says what is wrong and how to fix it."""


class MissingInput(ArsError, FileNotFoundError):
    """A file or folder the run needs is not there; the message names it and how to make it."""
