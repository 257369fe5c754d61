"""Chunk curation: selection rules over progress curves (pure) and the ``python -m ars.curation`` CLI.

May import ``ars.common`` and ``ars.data`` (curves and progress tables).
"""

from ars.curation.rule_config import RULES, RuleConfig, RuleError
from ars.curation.rules import SELECTION_COLUMNS, Selection, select

__all__ = ["RULES", "SELECTION_COLUMNS", "RuleConfig", "RuleError", "Selection", "select"]
