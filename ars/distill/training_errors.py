"""Named errors of training the progress model from a teacher (``python -m ars.distill``).

Each keeps the builtin kind a caller would expect (``ValueError`` for a bad value, ``KeyError`` for a
missing key, ``FileExistsError`` for a folder that is taken) and says what would be accepted.
"""

from __future__ import annotations

from ars.common.errors import ArsError
from ars.distill.errors import _Message


class TeacherMismatch(ArsError, ValueError):
    """The teacher's curves do not fit the dataset (episodes missing or extra, other lengths, another data
    fingerprint); the message lists the episodes that differ. Nothing is trained on misaligned labels."""


class TeacherError(ArsError, ValueError):
    """A teacher that cannot be read as given: not a scored run, a run without dataset entries, a table
    without its dataset."""


class LabelledError(ArsError, ValueError):
    """``labelled=`` outside (0, 1], naming episodes the dataset or teacher lacks, or too few to split."""


class DatasetCameraMissing(_Message, ArsError, KeyError):
    """A camera (or state) key the dataset does not record; the message lists the ones it has."""


class OutDirInUse(ArsError, FileExistsError):
    """``out=`` holds another run (or files that are not a distillation run): refused, nothing overwritten."""


class TrainSettingsError(ArsError, ValueError):
    """A training setting out of range (steps, batch size, evaluation and checkpoint intervals)."""
