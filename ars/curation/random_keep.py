"""The ``random_keep`` control: a seeded uniform subset of the rollout candidates, by default as large as
the zero rule keeps on the same curves, so "less data" can be told apart from "better data". Not a
curation rule: it never looks at progress beyond counting what the zero rule would keep."""

from __future__ import annotations

import numpy as np

from ars.curation.candidates import zero_kept
from ars.curation.rule_config import RuleConfig
from ars.curation.stage_bins import keep_count

# Second word of the random_keep seed: keeps its draw apart from other streams seeded by the run's seed
# (the sampler's are [seed, block] with small block numbers).
RANDOM_KEEP_STREAM = 0x5E1EC7ED


def random_kept(d: np.ndarray, rule: RuleConfig) -> tuple[np.ndarray, dict]:
    """A uniform subset of k candidates, without replacement, as a mask (N,) over the candidates' Δ_t
    ``d`` (N,), which are in (episode, frame) order (in points when the rollouts have them).

    k is the zero rule's kept count on the same candidates (ratio "zero"), else round(ratio·n) as
    :func:`keep_count` rounds. The subset is the first k of a permutation seeded by (random_seed, stream):
    a pure function of the seed and the candidates, and for one seed a larger ratio keeps a superset.
    """
    n = d.size
    if rule.random_ratio == "zero":
        k = int(zero_kept(d).sum())
        ratio = k / n
    else:
        ratio = float(rule.random_ratio)
        k = keep_count(ratio, n)
    chosen = np.random.default_rng([rule.random_seed, RANDOM_KEEP_STREAM]).permutation(n)[:k]
    kept = np.zeros(n, dtype=bool)
    kept[chosen] = True
    return kept, random_report(rule, ratio)


def random_report(rule: RuleConfig, ratio: float | None) -> dict:
    """Summary keys of random_keep (None for other rules); ratio None: no candidates to take it from."""
    if rule.name != "random_keep":
        return {"random_ratio_source": None, "random_ratio": None, "random_seed": None}
    fixed = rule.random_ratio != "zero"
    return {
        "random_ratio_source": "fixed" if fixed else "zero",
        "random_ratio": float(rule.random_ratio) if fixed else ratio,
        "random_seed": rule.random_seed,
    }
