"""Correct–Mismatch Progress Gap (`eq:cmpg`, `app:cmpg`).

CMPG = (1/N) Σ_i p⁺_{i,T_i} − (1/N) Σ_i max_{t ∈ 𝒯⁻_i} p⁻_{i,t}: the mean terminal progress under the correct
instruction minus the mean over pairs of the peak native progress under the mismatch instruction. Each
pair counts once, whatever its length or number of predictions. Units: progress (so it depends on the
output convention, `app:output-normalization`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ars.metrics.series import MetricsInputError, Series


@dataclass(frozen=True)
class CMPG:
    """correct_terminal: mean p⁺ at T over pairs; mismatch_peak: mean max p⁻ over pairs; gap: the
    first minus the second."""

    correct_terminal: float
    mismatch_peak: float

    @property
    def gap(self) -> float:
        return self.correct_terminal - self.mismatch_peak


def cmpg_terms(correct: Sequence[Series], mismatch: Sequence[Series]) -> CMPG:
    """Both terms of CMPG over N pairs (``correct[i]`` and ``mismatch[i]`` are the same video)."""
    if len(correct) != len(mismatch) or len(correct) == 0:
        raise MetricsInputError(
            f"CMPG needs N >= 1 pairs, one correct and one mismatch series each; got {len(correct)} correct "
            f"and {len(mismatch)} mismatch"
        )
    terminal = np.mean([s.progress_values[-1] for s in correct])
    peak = np.mean([s.progress_values.max() for s in mismatch])
    return CMPG(float(terminal), float(peak))


def cmpg(correct: Sequence[Series], mismatch: Sequence[Series]) -> float:
    """CMPG in progress units (1 − 0.99 = 0.01 for a ramp to 1 against a constant 0.99)."""
    return cmpg_terms(correct, mismatch).gap
