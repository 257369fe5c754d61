"""Per-configuration success rates with Wilson 95% intervals and pairwise Fisher exact tests (pure).

Counting rules: a timeout is a failure (the monitor marks timed-out trials as failures,
`app:realrobot-details`); an aborted trial is not a trial of the policy, so it is left out of ``n`` and
reported apart. Rates are fractions 0..1; percentages appear only in the printed tables.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from itertools import combinations
from typing import Any

from real_robot import stats
from real_robot.records import OUTCOMES


@dataclass(frozen=True)
class ConfigOutcomes:
    """The current outcome of every logged trial of one configuration."""

    config: str
    outcomes: Sequence[str]
    label: str | None = None
    planned: int | None = None


@dataclass(frozen=True)
class ConfigSummary:
    config: str
    label: str
    n: int  # success + failure + timeout
    successes: int
    failures: int  # operator-judged failures, timeouts excluded
    timeouts: int
    aborted: int
    planned: int | None
    rate: float | None
    ci_low: float | None
    ci_high: float | None


@dataclass(frozen=True)
class PairTest:
    a: str
    b: str
    p: float | None
    p_holm: float | None


@dataclass(frozen=True)
class Summary:
    configs: list[ConfigSummary]  # ascending success rate, as `tab:realrobot` lists them
    pairwise: list[PairTest]

    def to_json(self) -> dict[str, Any]:
        per: dict[str, Any] = {}
        for c in self.configs:
            row = asdict(c)
            row["pairwise"] = {}
            per[c.config] = row
        for t in self.pairwise:
            per[t.a]["pairwise"][t.b] = t.p
            per[t.b]["pairwise"][t.a] = t.p
        # Configurations at the top level (names start with a letter or digit); the rest under "_".
        return {
            **per,
            "_meta": {
                "confidence": 0.95,
                "interval": "wilson",
                "test": "fisher_exact_two_sided",
                "counting": "timeouts count as failures; aborted trials are excluded from n",
                "order": [c.config for c in self.configs],
            },
            "_pairwise": [asdict(t) for t in self.pairwise],
        }


def summarize_one(c: ConfigOutcomes) -> ConfigSummary:
    counts = Counter(c.outcomes)
    unknown = set(counts) - set(OUTCOMES)
    if unknown:
        raise ValueError(f"{c.config}: unknown outcomes {sorted(unknown)}")
    s, f, t, a = (counts[o] for o in OUTCOMES)
    n = s + f + t
    ci = stats.wilson(s, n)
    return ConfigSummary(
        config=c.config,
        label=c.label or c.config,
        n=n,
        successes=s,
        failures=f,
        timeouts=t,
        aborted=a,
        planned=c.planned,
        rate=s / n if n else None,
        ci_low=ci[0] if ci else None,
        ci_high=ci[1] if ci else None,
    )


def summarize(groups: Iterable[ConfigOutcomes]) -> Summary:
    rows = sorted((summarize_one(g) for g in groups), key=lambda r: (r.rate is None, r.rate or 0.0, r.config))
    pairs = [
        (a.config, b.config, stats.fisher_two_sided(a.successes, a.n, b.successes, b.n))
        for a, b in combinations(rows, 2)
    ]
    valid = [p for _, _, p in pairs if p is not None]
    adjusted = iter(stats.holm(valid))
    tests = [PairTest(a, b, p, next(adjusted) if p is not None else None) for a, b, p in pairs]
    return Summary(rows, tests)


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.1f}"


def _best(summary: Summary) -> set[str]:
    rates = [c.rate for c in summary.configs if c.rate is not None]
    top = max(rates, default=None)
    return {c.config for c in summary.configs if top is not None and c.rate == top}


def text_table(summary: Summary) -> str:
    """The `tab:realrobot` layout (configuration, success %) with n, interval and exclusions beside it."""
    best = _best(summary)
    head = ("Configuration", "Success (%) ↑", "n", "95% CI (%)", "timeouts", "aborted")
    body = [
        (
            c.label,
            _pct(c.rate) + (" *" if c.config in best else "  "),
            str(c.n),
            "n/a" if c.ci_low is None else f"{_pct(c.ci_low)}-{_pct(c.ci_high)}",
            str(c.timeouts),
            str(c.aborted),
        )
        for c in summary.configs
    ]
    widths = [max(len(r[i]) for r in [head, *body]) for i in range(len(head))]
    fmt = lambda r: "  ".join(  # noqa: E731
        r[i].ljust(widths[i]) if i == 0 else r[i].rjust(widths[i]) for i in range(len(r))
    )
    rule = "-" * len(fmt(head))
    lines = [rule, fmt(head), rule, *map(fmt, body), rule]
    lines.append("* highest success rate; timeouts count as failures, aborted trials are not in n")
    label = {c.config: c.label for c in summary.configs}
    for t in summary.pairwise:
        p = "n/a" if t.p is None else f"{t.p:.3f}"
        holm = "" if t.p_holm is None or len(summary.pairwise) < 2 else f" (Holm {t.p_holm:.3f})"
        lines.append(f"{label[t.a]} vs {label[t.b]}: Fisher exact two-sided p = {p}{holm}")
    return "\n".join(lines)


def latex_table(summary: Summary) -> str:
    """A booktabs tabular in the `tab:realrobot` layout; the highest rate is bold."""
    best = _best(summary)

    def esc(s: str) -> str:
        for a, b in (("\\", r"\textbackslash{}"), ("&", r"\&"), ("%", r"\%"), ("_", r"\_")):
            s = s.replace(a, b)
        return s

    rows = []
    for c in summary.configs:
        cell = _pct(c.rate)
        rows.append(f"{esc(c.label)} & {rf'\textbf{{{cell}}}' if c.config in best else cell} \\\\")
    return "\n".join(
        [r"\begin{tabular}{lc}", r"\toprule", r"Configuration & Success (\%) $\uparrow$ \\", r"\midrule"]
        + rows
        + [r"\bottomrule", r"\end{tabular}", ""]
    )
