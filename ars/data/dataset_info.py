"""A LeRobot dataset's metadata (``meta/info.json``) read without loading LeRobot: for the checks that run
before any data is touched (features, format version, rendered or not)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ars.common.config import ConfigError


def read_info(root: str | Path) -> dict[str, Any] | None:
    """The parsed ``<root>/meta/info.json`` (None when there is none); a malformed one is a ConfigError
    naming the file."""
    info = Path(root) / "meta" / "info.json"
    if not info.is_file():
        return None
    try:
        doc = json.loads(info.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise ConfigError(f"{info}: not a LeRobot dataset's info.json ({e}); rebuild or re-download it") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("features"), dict):
        raise ConfigError(f"{info}: not a LeRobot dataset's info.json (no 'features' mapping)")
    return doc


def info_features(root: str | Path) -> dict[str, dict] | None:
    """feature name -> {"dtype", "shape", ...} of the dataset at ``root`` (None when it has no metadata)."""
    doc = read_info(root)
    return None if doc is None else dict(doc["features"])
