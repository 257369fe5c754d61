"""Pure parts of the GVL-style single-prompt baseline (`app:gvl-single-prompt`): which frames are shown,
in which order, the prompt, parsing the reply, and mapping the answers back to time order.

Frames are original indices 0..T. Labels are what the model sees: ``Frame 1`` .. ``Frame N`` in
presentation order; ``Frame 1`` is always the episode's first frame, the 0% reference. In the shuffled
presentation the other frames are permuted with a seed derived from (seed, dataset, episode), so a rerun
shows the same order. Percentages are floats 0..100 (model units); progress is percent / 100.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from ars.common.errors import ArsError
from ars.scorers import baseline_prompts as bp

ORDERS = tuple(bp.GVL_ORDER)


class GvlParseError(ArsError, ValueError):
    """The reply does not give a usable percentage for every shown frame; the message says what is off."""


def episode_seed(seed: int, dataset: str, local_index: int) -> int:
    """A 63-bit seed for one episode's shuffle, stable across runs and dataset orders in the config."""
    digest = hashlib.sha256(f"{int(seed)}/{dataset}/{int(local_index)}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def presentation(frames: Sequence[int], order: str, seed: int) -> list[int]:
    """Original frame indices in the order they are shown (label k shows ``result[k - 1]``).

    Args:
        frames: the shown frames, ascending, starting with 0 (the reference).
        order: "chronological" (time order) or "shuffled" (reference first, the rest permuted).
        seed: the episode's shuffle seed (see :func:`episode_seed`); unused for chronological.
    """
    if order not in ORDERS:
        raise ValueError(f"order={order!r} is unknown; use one of: {', '.join(ORDERS)}")
    shown = [int(f) for f in frames]
    if not shown or shown[0] != 0 or any(b <= a for a, b in zip(shown, shown[1:], strict=False)):
        raise ValueError(f"shown frames must be ascending and start at the reference frame 0, got {shown}")
    if order == "chronological" or len(shown) <= 2:
        return shown
    rest = np.asarray(shown[1:], dtype=np.int64)
    return [0, *(int(f) for f in np.random.default_rng(seed).permutation(rest))]


def user_content(
    instruction: str, hints: str, order: str, image_parts: Sequence[dict[str, Any]]
) -> list[dict[str, Any]]:
    """The user turn's content parts: instructions, then each label followed by its image, then the
    answer format. ``image_parts`` are ``image_url`` parts in presentation order (at least 2)."""
    n = len(image_parts)
    if n < 2:
        raise ValueError(f"a GVL prompt needs the reference and at least one more frame, got {n} image(s)")
    intro = bp.GVL_INTRO.format(
        task=bp.task_text(instruction, hints), n=n, order=bp.GVL_ORDER[order].format(n=n)
    )
    parts: list[dict[str, Any]] = [{"type": "text", "text": intro}]
    for label, image in enumerate(image_parts, start=1):
        text = bp.GVL_REFERENCE_LABEL if label == 1 else bp.GVL_LABEL.format(label=label)
        parts += [{"type": "text", "text": text}, image]
    parts.append({"type": "text", "text": bp.GVL_ANSWER.format(n=n)})
    return parts


def messages(
    instruction: str, hints: str, order: str, image_parts: Sequence[dict[str, Any]]
) -> list[dict[str, Any]]:
    """The whole request: the system prompt and one user turn."""
    return [
        {"role": "system", "content": bp.GVL_SYSTEM},
        {"role": "user", "content": user_content(instruction, hints, order, image_parts)},
    ]


# "Frame 12", "**Frame 12**", "frame #12", '"Frame 12"' ... up to the next label or the end of the line.
_LABEL = re.compile(r"\bframe\s*#?\s*(\d+)\b", re.IGNORECASE)
_PERCENT = re.compile(r"(-?\d+(?:\.\d+)?)\s*%")
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def _value(segment: str) -> float | None:
    """The percentage a label's segment gives: its first ``N%``, else its only number, else None."""
    percents = _PERCENT.findall(segment)
    if percents:
        return float(percents[0])
    numbers = _NUMBER.findall(segment)
    return float(numbers[0]) if len(numbers) == 1 else None


def parse_percentages(text: str, n: int) -> dict[int, float]:
    """{label: percent} for labels 2..n from the model's reply; raises GvlParseError.

    Each ``Frame k`` mention opens a segment that runs to the next mention or the end of its line; the
    segment's value is its first ``N%`` or, without a percent sign, its single number. When a label is
    given several values the last one counts (a model may restate its answer). Label 1 (the reference,
    fixed at 0%) and labels above n are ignored. Every label 2..n needs a value in [0, 100].
    """
    if n < 2:
        raise ValueError(f"n must be >= 2, got {n}")
    found: dict[int, float] = {}
    for line in (text or "").splitlines():
        marks = list(_LABEL.finditer(line))
        for i, m in enumerate(marks):
            end = marks[i + 1].start() if i + 1 < len(marks) else len(line)
            value = _value(line[m.end() : end])
            if value is not None:
                found[int(m.group(1))] = value
    missing = [k for k in range(2, n + 1) if k not in found]
    if missing:
        shown = ", ".join(map(str, missing[:10])) + (" ..." if len(missing) > 10 else "")
        raise GvlParseError(
            f"the reply gives no percentage for {len(missing)} of frames 2..{n} (labels {shown}); "
            f"reply starts {(text or '').strip()[:200]!r}"
        )
    bad = {k: v for k, v in found.items() if 2 <= k <= n and not 0.0 <= v <= 100.0}
    if bad:
        k, v = next(iter(bad.items()))
        raise GvlParseError(f"frame {k}: percentage {v:g} is outside [0, 100] ({len(bad)} such value(s))")
    return {k: found[k] for k in range(2, n + 1)}


def to_time_order(shown: Sequence[int], percents: dict[int, float]) -> tuple[list[int], list[float]]:
    """(frames ascending, percent per frame) from presentation order and {label: percent} of labels
    2..N; the reference frame (label 1) gets 0."""
    by_frame = {int(shown[0]): 0.0}
    for label, frame in enumerate(shown[1:], start=2):
        by_frame[int(frame)] = float(percents[label])
    frames = sorted(by_frame)
    return frames, [by_frame[f] for f in frames]
