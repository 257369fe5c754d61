"""All semantic-mismatch metrics of a set of pairs, as the ``metrics.json`` dict, and its text table."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ars.metrics.cmpg import cmpg_terms
from ars.metrics.fpsr import epcr, fpsr
from ars.metrics.series import MetricsInputError, Pair
from ars.metrics.tolerance import ETAS, tolerance_table
from ars.metrics.voc import voc


def evaluate(pairs: Sequence[Pair]) -> dict[str, Any]:
    """Metrics of N pairs: fractions 0..1 (CMPG in progress units), FPSR/EPCR at η = 0 plus the table.

    Keys: voc, fpsr, epcr, cmpg, tolerance {η: {fpsr, epcr}}, cmpg_terms {correct_terminal,
    mismatch_peak}, n_pairs, series_in_points {correct, mismatch} (how many were compared in integers),
    points_scales (sorted distinct scales of those series).
    """
    if not pairs:
        raise MetricsInputError("no pairs to evaluate")
    correct = [p.correct for p in pairs]
    mismatch = [p.mismatch for p in pairs]
    terms = cmpg_terms(correct, mismatch)
    return {
        "voc": voc(correct),
        "fpsr": fpsr(mismatch, 0),
        "epcr": epcr(correct, 0),
        "cmpg": terms.gap,
        "tolerance": tolerance_table(correct, mismatch, ETAS),
        "cmpg_terms": {"correct_terminal": terms.correct_terminal, "mismatch_peak": terms.mismatch_peak},
        "n_pairs": len(pairs),
        "series_in_points": {
            "correct": sum(s.points is not None for s in correct),
            "mismatch": sum(s.points is not None for s in mismatch),
        },
        "points_scales": sorted({s.scale for s in correct + mismatch if s.scale is not None}),
    }


def format_table(metrics: dict[str, Any]) -> str:
    """A short human-readable summary of :func:`evaluate`'s dict."""
    lines = [
        f"semantic-mismatch metrics over {metrics['n_pairs']} pairs (native predictions)",
        f"  VOC   {metrics['voc']:.3f}",
        f"  FPSR  {metrics['fpsr']:.3f}   (eta = 0)",
        f"  EPCR  {metrics['epcr']:.3f}   (eta = 0)",
        f"  CMPG  {metrics['cmpg']:.3f}   (= {metrics['cmpg_terms']['correct_terminal']:.3f} correct terminal"
        f" - {metrics['cmpg_terms']['mismatch_peak']:.3f} mismatch peak)",
        "  eta      FPSR / EPCR",
    ]
    for eta, v in metrics["tolerance"].items():
        lines.append(f"  {eta:<8} {v['fpsr']:.3f} / {v['epcr']:.3f}")
    n_pts = metrics["series_in_points"]
    if n_pts["correct"] or n_pts["mismatch"]:
        lines.append(
            f"  integer points (scale {', '.join(map(str, metrics['points_scales']))}) used for "
            f"{n_pts['correct']} correct and {n_pts['mismatch']} mismatch series"
        )
    return "\n".join(lines)
