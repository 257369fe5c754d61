"""Named errors of the progress model: each says what is wrong and what would be accepted."""

from __future__ import annotations

from ars.common.errors import ArsError, MissingInput


class _Message:
    """Mixed into the ``KeyError`` kinds so ``str(error)`` is the message, not its quoted repr."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class PrivilegedInput(ArsError, ValueError):
    """A ``privileged.*`` feature (simulator-only state) was asked for as a model input."""


class ProgressConfigError(ArsError, ValueError):
    """A bad value in the progress model's config: a size below 1, an empty or repeated task vocabulary."""


class UnseenTask(_Message, ArsError, KeyError):
    """A task string that is not in the model's task vocabulary (its embedding has no row for it)."""


class MissingCamera(_Message, ArsError, KeyError):
    """A camera (or state) key the model reads is not in the batch or frames given; lists the keys there."""


class ProgressInputError(ArsError, ValueError):
    """Frames or state of the wrong shape, dtype or length."""


class NotAProgressModel(MissingInput):
    """A folder that holds no saved progress model (no config/weights, or a config of another type)."""


class NotReset(ArsError, RuntimeError):
    """``ProgressModel.step`` was called before ``reset(task)`` named the episode's task."""
