"""Bar chart of success rates with Wilson 95% intervals (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

from ars.common import atomic
from real_robot.summary import Summary


def success_bars(summary: Summary, path: Path, title: str = "Real-robot success") -> Path | None:
    """One bar per configuration (in table order) with its interval; None when no configuration has trials."""
    rows = [c for c in summary.configs if c.rate is not None]
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rates = [100 * c.rate for c in rows]
    low = [100 * (c.rate - c.ci_low) for c in rows]
    high = [100 * (c.ci_high - c.rate) for c in rows]
    best = max(rates)
    fig, ax = plt.subplots(figsize=(max(4.0, 1.3 * len(rows) + 1.5), 3.4))
    x = range(len(rows))
    colors = ["tab:orange" if r == best else "tab:blue" for r in rates]
    ax.bar(x, rates, color=colors, alpha=0.85)
    ax.errorbar(x, rates, yerr=[low, high], fmt="none", ecolor="black", capsize=4, lw=1.2)
    for i, c in enumerate(rows):
        ax.text(i, 100 * c.ci_high + 1.5, f"{rates[i]:.1f}%\nn={c.n}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(list(x), [c.label for c in rows], rotation=20, ha="right", fontsize=8)
    ax.set_ylim(0, 112)
    ax.set_yticks(range(0, 101, 20))
    ax.set_ylabel("success (%)")
    ax.set_title(f"{title} (Wilson 95% intervals; timeouts = failures)", fontsize=9)
    fig.tight_layout()
    atomic.write_bytes_with(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return path
