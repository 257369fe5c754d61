"""Small helpers the baseline scorers share: integer parameter checks that name the key, and the short
digest that stands for a hints table (or any JSON-able object) in a provenance record."""

from __future__ import annotations

import hashlib
import json
from typing import Any


def check_int(name: str, value: Any, lo: int, hi: int | None = None, extra: str = "") -> None:
    """Raise ValueError naming ``name`` unless ``value`` is an int (not a bool) in [lo, hi]."""
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if not (is_int and value >= lo and (hi is None or value <= hi)):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ValueError(f"{name} must be an integer {rng}{(' ' + extra) if extra else ''}, got {value!r}")


def digest(obj: Any) -> str | None:
    """16 hex characters of the SHA-256 of ``obj`` as sorted JSON; None for an empty or missing object."""
    if not obj:
        return None
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]
