"""``observation.environment_state`` from named per-frame features, with relative terms.

Each entry of ``policy.env_state_keys`` is a feature name (``privileged.object_pos``) or the difference
of two features of equal width (``privileged.object_pos - privileged.tcp_pos``: the object relative to
the gripper, as ManiSkill's state observations give it). The terms are concatenated in order. Training
(``state_chunks``) and evaluation (``policy_rollout``) compose the vector with the same function, so
the policy sees identical inputs in both. Pure numpy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ars.common.errors import ArsError


class EnvStateError(ArsError, ValueError):
    """A malformed term or a missing feature; the message names the term."""


@dataclass(frozen=True)
class Term:
    plus: str
    minus: str | None = None

    def __str__(self) -> str:
        return self.plus if self.minus is None else f"{self.plus} - {self.minus}"


def parse(specs: Sequence[str]) -> list[Term]:
    """Terms of ``policy.env_state_keys``; ``"A - B"`` is a difference (spaces around the minus)."""
    terms = []
    for spec in specs:
        parts = [p.strip() for p in f" {spec} ".split(" - ")]
        if len(parts) > 2 or not all(parts) or any(p.startswith("-") or p.endswith("-") for p in parts):
            raise EnvStateError(
                f"policy.env_state_keys entry {spec!r}: use a feature name or 'A - B' (two feature names)"
            )
        terms.append(Term(parts[0], parts[1] if len(parts) == 2 else None))
    return terms


def source_keys(terms: Sequence[Term]) -> list[str]:
    """The features the terms read, each once, in first-use order."""
    keys: list[str] = []
    for t in terms:
        for k in (t.plus, t.minus):
            if k is not None and k not in keys:
                keys.append(k)
    return keys


def compose(values: Mapping[str, np.ndarray], terms: Sequence[Term]) -> np.ndarray:
    """Concatenate the terms: arrays of shape (d,) give (D,), arrays of shape (N, d) give (N, D), float32.

    ``values`` maps each source feature to its array; every term's width is its feature's last dim.
    """
    missing = [k for k in source_keys(terms) if k not in values]
    if missing:
        raise EnvStateError(f"env state feature(s) {missing} not available; have {sorted(values)}")
    parts = []
    for t in terms:
        a = np.asarray(values[t.plus], dtype=np.float32)
        if t.minus is not None:
            b = np.asarray(values[t.minus], dtype=np.float32)
            if a.shape != b.shape:
                raise EnvStateError(f"env state term '{t}': shapes {a.shape} and {b.shape} differ")
            a = a - b
        parts.append(a)
    if not parts:
        return np.zeros((0,), dtype=np.float32)
    return np.concatenate(parts, axis=-1).astype(np.float32)
