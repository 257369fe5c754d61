"""Reward-quality metrics for the semantic-mismatch benchmark and progress-curve diagnostics.

Pure functions over native predictions (numpy/pandas only): VOC (:mod:`.voc`), FPSR/EPCR (:mod:`.fpsr`),
CMPG (:mod:`.cmpg`), the tolerance table (:mod:`.tolerance`), output conventions (:mod:`.normalization`)
and dense-curve diagnostics (:mod:`.diagnostics`). :mod:`.table` reads the predictions file;
``python -m ars.metrics`` runs it all (:mod:`.__main__`). Imports nothing of ``ars`` but the utilities
(in the command line only).
"""

from ars.metrics.cmpg import cmpg, cmpg_terms
from ars.metrics.fpsr import covered_fraction, epcr, fpsr, fpsr_one
from ars.metrics.series import MetricsInputError, Pair, Series
from ars.metrics.tolerance import ETAS, tolerance_table
from ars.metrics.voc import voc, voc_one

__all__ = [
    "ETAS",
    "MetricsInputError",
    "Pair",
    "Series",
    "cmpg",
    "cmpg_terms",
    "covered_fraction",
    "epcr",
    "fpsr",
    "fpsr_one",
    "tolerance_table",
    "voc",
    "voc_one",
]
