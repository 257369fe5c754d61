"""A reviewer's correction of a progress curve: segments in points 0..1000 at original frames. Pure.

A segment ``(start, end, start_value, end_value)`` sets frames ``start..end`` (inclusive) to the straight
line from ``start_value`` to ``end_value``, rounded as the ARS harness rounds (``edit_progress_segments``);
frames no segment covers keep the scorer's value. Corrections are in points for every scorer: a scorer
with floats 0..1 is read as ``round(1000 * p)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ars.common.errors import ArsError

SCALE = 1000  # progress points, as in the ARS harness


@dataclass(frozen=True)
class Segment:
    start: int  # first frame (original index)
    end: int  # last frame, inclusive
    start_value: int  # points 0..1000
    end_value: int

    def to_dict(self) -> dict[str, int]:
        return {
            "start": self.start,
            "end": self.end,
            "start_value": self.start_value,
            "end_value": self.end_value,
        }


class CorrectionError(ArsError, ValueError):
    """A correction that cannot be stored; the message is the reason shown to the reviewer."""


def parse_segments(text: str) -> list[Segment]:
    """Segments from the form's text: one ``start end start_value end_value`` per line (commas allowed)."""
    out = []
    for n, line in enumerate(text.strip().splitlines(), 1):
        parts = line.replace(",", " ").split()
        if not parts:
            continue
        if len(parts) != 4:
            raise CorrectionError(
                f"line {n} ({line.strip()!r}): four integers: start frame, end frame, start value, end value"
            )
        try:
            out.append(Segment(*(int(p) for p in parts)))
        except ValueError:
            raise CorrectionError(
                f"line {n} ({line.strip()!r}): frames and values must be integers"
            ) from None
    return out


def segments_from_dicts(rows: Sequence[dict]) -> list[Segment]:
    return [Segment(int(r["start"]), int(r["end"]), int(r["start_value"]), int(r["end_value"])) for r in rows]


def check_segments(segments: Sequence[Segment], last_frame: int) -> None:
    """Raise CorrectionError naming the first problem: no segment, frames outside ``0..last_frame``, a
    segment that ends before it starts, values outside 0..1000, segments out of frame order or
    overlapping, a one-frame segment with two values."""
    if not segments:
        raise CorrectionError("a correction needs at least one segment")
    for i, g in enumerate(segments):
        name = f"segment {i + 1} ({g.start}..{g.end})"
        if not (0 <= g.start <= last_frame and 0 <= g.end <= last_frame):
            raise CorrectionError(f"{name}: frames must lie in 0..{last_frame} (the episode's frames)")
        if g.end < g.start:
            raise CorrectionError(f"{name}: the end frame comes before the start frame")
        for v in (g.start_value, g.end_value):
            if not 0 <= v <= SCALE:
                raise CorrectionError(f"{name}: value {v} is outside 0..{SCALE} progress points")
        if g.start == g.end and g.start_value != g.end_value:
            raise CorrectionError(
                f"{name}: a one-frame segment takes one value, got {g.start_value} and {g.end_value}"
            )
        if i:
            prev = segments[i - 1]
            if g.start < prev.start:
                raise CorrectionError(
                    f"{name}: segments must be in frame order (it starts before segment {i})"
                )
            if g.start <= prev.end:
                raise CorrectionError(f"{name}: overlaps segment {i} ({prev.start}..{prev.end})")


def _round(x: np.ndarray) -> np.ndarray:
    """Half away from zero, clipped to 0..1000: the harness's rounding of edits."""
    return np.clip(np.sign(x) * np.floor(np.abs(x) + 0.5), 0, SCALE).astype(np.int64)


def as_points(progress: Sequence[float] | np.ndarray) -> np.ndarray:
    """Dense progress floats 0..1 as points 0..1000 (int64), rounded half away from zero."""
    return _round(np.asarray(progress, dtype=np.float64) * SCALE)


def apply_segments(base: Sequence[int] | np.ndarray, segments: Sequence[Segment]) -> np.ndarray:
    """``base`` (points per frame 0..T) with ``segments`` applied; int64 (T+1,). Segments must pass
    ``check_segments`` for ``len(base) - 1``."""
    out = np.asarray(base, dtype=np.int64).copy()
    for g in segments:
        n = g.end - g.start + 1
        out[g.start : g.end + 1] = (
            g.start_value if n == 1 else _round(np.linspace(g.start_value, g.end_value, n))
        )
    return out


def curve_in_force(
    decision: Any, fingerprint: str, points: Sequence[int] | None
) -> tuple[str, np.ndarray | None]:
    """What a review decision (``review_store.Decision`` or None) makes of an episode's curve ``points``
    (points per frame 0..T; None: the episode has no scored curve): ``(kind, curve in force)``.

    ``kind``: "none" (no decision), "stale" (made on other recorded data than ``fingerprint``, or a
    correction of a curve there no longer is: ignored), "accept", "exclude" (the curve is None) or
    "correct" (the corrected curve).
    """
    base = None if points is None else np.asarray(points, dtype=np.int64)
    if decision is None:
        return "none", base
    if decision.fingerprint != fingerprint:
        return "stale", base
    if decision.kind == "exclude":
        return "exclude", None
    if decision.kind == "correct":
        if base is None:
            return "stale", None
        return "correct", apply_segments(base, segments_from_dicts(decision.segments))
    return decision.kind, base
