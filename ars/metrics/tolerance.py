"""The tolerance-sensitivity table: FPSR(η) / EPCR(η) for a few η (`tab:fpsr-sensitivity`)."""

from __future__ import annotations

from collections.abc import Sequence
from decimal import Decimal

from ars.metrics.fpsr import Eta, as_fraction, epcr, fpsr
from ars.metrics.series import Series

# The tolerances of tab:fpsr-sensitivity, spelled as decimals (they are also the JSON keys).
ETAS: tuple[str, ...] = ("0", "0.0001", "0.001", "0.005", "0.01")


def eta_key(eta: Eta) -> str:
    """η as a plain decimal string without exponent or trailing zeros: 1e-4 → "0.0001", 0.0 → "0"."""
    as_fraction(eta)  # validates
    return format(Decimal(str(eta)).normalize(), "f")


def tolerance_table(
    correct: Sequence[Series], mismatch: Sequence[Series], etas: Sequence[Eta] = ETAS
) -> dict[str, dict[str, float]]:
    """{eta_key(η): {"fpsr": FPSR(η) on mismatch series, "epcr": EPCR(η) on correct series}}, in η order."""
    return {eta_key(e): {"fpsr": fpsr(mismatch, e), "epcr": epcr(correct, e)} for e in etas}
