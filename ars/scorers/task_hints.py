"""Task hints: per-dataset clarifications appended to an instruction under "Task-specific hints:".

File layout (YAML): a mapping from the exact instruction to one hint or a list of hints::

    "put both the alphabet soup and the tomato sauce in the basket": "both items must end inside ..."
"""

from __future__ import annotations

from pathlib import Path


def load_hints(path: str | Path) -> dict[str, str]:
    """{instruction: hint text (lines joined)}; errors name the file and the bad entry."""
    import yaml

    p = Path(path).expanduser()
    if not p.is_file():
        raise ValueError(f"hints file {p} not found; set curation.scorer.params.hints=PATH or null")
    doc = yaml.safe_load(p.read_text()) or {}
    if not isinstance(doc, dict):
        raise ValueError(f"{p}: expected a mapping from instruction to hint(s)")
    out = {}
    for instruction, hint in doc.items():
        hints = hint if isinstance(hint, list) else [hint]
        if not all(isinstance(h, str) and h.strip() for h in hints):
            raise ValueError(f"{p}: hints for {instruction!r} must be non-empty strings")
        out[str(instruction)] = "\n".join(f"- {h.strip()}" for h in hints)
    return out
