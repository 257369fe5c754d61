"""Chunk curation: selection rules over progress curves (pure) and the ``python -m ars.curation`` CLI.

May import ``ars.common`` and ``ars.data`` (curves and progress tables).
"""

from ars.curation.rules import RULES, SELECTION_COLUMNS, RuleConfig, RuleError, Selection, select

__all__ = ["RULES", "SELECTION_COLUMNS", "RuleConfig", "RuleError", "Selection", "select"]
