"""Task hints: per-dataset clarifications appended to an instruction under "Task-specific hints:".

File layout (YAML): a mapping from the exact instruction to one hint or a list of hints::

    "put both the alphabet soup and the tomato sauce in the basket": "both items must end inside ..."
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ars.common.errors import ArsError
from ars.common.yaml_file import read_yaml

LAYOUT = "a mapping from the exact instruction to a hint or a list of hints (ars/scorers/task_hints.py)"


class HintsError(ArsError, ValueError):
    """A missing or malformed hints file; the message names the file, the entry and the fix."""


def _hint_lines(p: Path, instruction: Any, hint: Any) -> str:
    """One ``- hint`` line per hint of ``instruction``; raises HintsError naming the entry."""
    hints = hint if isinstance(hint, list) else [hint]
    if not hints or not all(isinstance(h, str) and h.strip() for h in hints):
        raise HintsError(
            f"{p}: hints for {instruction!r} must be a non-empty string or a list of them, got {hint!r}"
        )
    return "\n".join(f"- {h.strip()}" for h in hints)


def load_hints(path: str | Path) -> dict[str, str]:
    """{instruction: hint text (lines joined)}; errors name the file and the bad entry."""
    p = Path(path).expanduser()
    if not p.is_file():
        raise HintsError(f"hints file {p} not found; set curation.scorer.params.hints=PATH or null")
    doc = read_yaml(p, HintsError, f"hints file {p}")
    if doc is None:  # an empty file: no hints
        return {}
    if not isinstance(doc, dict):
        raise HintsError(f"{p}: expected {LAYOUT}, got {type(doc).__name__}")
    return {str(instruction): _hint_lines(p, instruction, hint) for instruction, hint in doc.items()}
