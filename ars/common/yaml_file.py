"""Reading a user's YAML file (hints, references, telemetry limits and feed settings) with named errors.

A missing file, unreadable text or a syntax error raises the caller's error class with a message that
starts with how the caller names the file (``limits=PATH``, ``hints file PATH``), then the problem and
the fix. ``yaml`` is imported on first use, so the utilities stay light.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def yaml_problem(e: Exception) -> str:
    """``line L, column C: problem`` of a YAML syntax error (its first line when it has no position)."""
    mark = getattr(e, "problem_mark", None)
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    return f"line {mark.line + 1}, column {mark.column + 1}: {problem}" if mark else problem


def read_yaml(path: Path, error: type[ValueError], given: str) -> Any:
    """The YAML document of ``path`` (None for an empty file); ``given`` names the argument in messages."""
    import yaml

    if not path.is_file():
        raise error(f"{given}: no such file" if not path.exists() else f"{given}: is not a file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise error(f"{given}: cannot be read ({e}); give a UTF-8 YAML file") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise error(f"{given}: not valid YAML ({yaml_problem(e)}); fix the syntax") from None


def type_name(value: Any) -> str:
    """``list``, ``str``, ``nothing``: how a message names what the file held instead."""
    return "nothing" if value is None else type(value).__name__
