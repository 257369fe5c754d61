"""Settings of a chunk-selection rule, checked where they enter (``RuleConfig``), and the rule names."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ars.common.errors import ArsError
from ars.common.registry import Registry

# name -> rule(pool, config, scale) -> RuleOutcome (ars.curation.rules); a plugin registers its own here
RULES: Registry = Registry("selection rule", "curation.rule")
for _name in ("none", "success_only", "zero", "stage", "random_keep"):
    RULES.register(_name, lazy=f"ars.curation.rules:{_name}_rule")


class RuleError(ArsError, ValueError):
    """Invalid rule settings; the message names the key and what is accepted."""


@dataclass(frozen=True)
class RuleConfig:
    """Settings of a selection rule.

    Attributes:
        name: one of RULES.
        horizon: H, chunk length in frames (>= 1).
        bins: B, number of equal-width progress bins (stage rule).
        alpha: fraction of candidates kept per bin (stage rule), in (0, 1].
        require_positive: stage rule only keeps chunks with Δ_t > 0 as well.
        include_tail: also take starts t with t + H past the last frame (Δ_t then uses the last frame).
        random_ratio: random_keep rule: "zero" (the retained ratio the zero rule gives on the same curves
            and horizon) or a number in (0, 1]; a numeric string is read as that number.
        random_seed: random_keep rule: seed of the subset (an integer >= 0).
    """

    name: str = "zero"
    horizon: int = 10
    bins: int = 8
    alpha: float = 0.3
    require_positive: bool = False
    include_tail: bool = False
    random_ratio: str | float = "zero"
    random_seed: int = 0

    def __post_init__(self) -> None:
        if self.name not in RULES:
            raise RuleError(f"rule={self.name!r} is unknown; known rules: {', '.join(RULES.names())}")
        if not isinstance(self.horizon, int) or isinstance(self.horizon, bool) or self.horizon < 1:
            raise RuleError(f"horizon must be an integer >= 1, got {self.horizon!r}")
        if not isinstance(self.bins, int) or isinstance(self.bins, bool) or self.bins < 1:
            raise RuleError(f"bins must be an integer >= 1, got {self.bins!r}")
        if not (0.0 < float(self.alpha) <= 1.0):
            raise RuleError(f"alpha must lie in (0, 1], got {self.alpha!r}")
        object.__setattr__(self, "random_ratio", _random_ratio(self.random_ratio))
        seed = self.random_seed
        if not isinstance(seed, int | np.integer) or isinstance(seed, bool) or seed < 0:
            raise RuleError(
                f"curation.random_seed must be an integer >= 0 (null: the run's seed), got {seed!r}"
            )
        object.__setattr__(self, "random_seed", int(seed))


def _random_ratio(value: object) -> str | float:
    if isinstance(value, str) and value == "zero":
        return value
    number = None
    if isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool):
        number = float(value)
    elif isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            pass
    if number is None or not (0.0 < number <= 1.0):  # also refuses NaN
        raise RuleError(
            "curation.random_ratio must be 'zero' (the retained ratio of the zero rule on the same curves) "
            f"or a number in (0, 1], got {value!r}"
        )
    return number
