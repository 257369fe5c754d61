"""Interleaved, randomised trial schedule across configurations (pure).

Hardware drifts over a day (temperature, wear, lighting), so comparing configurations evaluated one
after another confounds the policy with the time of day. The schedule is a sequence of permuted blocks:
block ``r`` holds trial ``r`` of every configuration that plans more than ``r`` trials, in an order
shuffled by the seed. Every configuration therefore sees the same drift, and the schedule is a pure
function of ``(configs, planned, seed)``, so a resumed run recomputes it instead of storing it.
"""

from __future__ import annotations

import random
from collections.abc import Collection, Mapping, Sequence


def interleaved(configs: Sequence[str], planned: Mapping[str, int], seed: int) -> list[tuple[str, int]]:
    """All ``(config, trial_index)`` pairs in schedule order."""
    if len(set(configs)) != len(configs):
        raise ValueError(f"configs {list(configs)} name a configuration twice")
    missing = [c for c in configs if c not in planned]
    if missing:
        raise ValueError(f"no planned trial count for {missing}")
    rng = random.Random(seed)
    order: list[tuple[str, int]] = []
    for r in range(max((planned[c] for c in configs), default=0)):
        block = [c for c in configs if planned[c] > r]
        rng.shuffle(block)
        order.extend((c, r) for c in block)
    return order


def next_slot(
    schedule: Sequence[tuple[str, int]], done: Collection[tuple[str, int]]
) -> tuple[int, str, int] | None:
    """First ``(position, config, trial)`` not yet logged; None when the schedule is complete.

    Trials logged out of order (e.g. with ``python -m real_robot log``) are skipped, so a gap left by a
    crash is filled before the schedule moves on.
    """
    for pos, (config, trial) in enumerate(schedule):
        if (config, trial) not in done:
            return pos, config, trial
    return None
