"""Plots of curation results (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ars.common import atomic
from ars.data.curve import Curve


def progress_curves(
    curves: list[Curve], selection: pd.DataFrame, horizon: int, path: Path, title: str, n: int = 6
) -> Path | None:
    """Up to ``n`` progress curves (rollouts first, spread over successes and failures) with kept chunk
    starts marked; writes a PNG at ``path``. Returns None when there is nothing to plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    chosen = _pick(curves, n)
    if not chosen:
        return None
    cols = min(3, len(chosen))
    rows = (len(chosen) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.8 * rows), squeeze=False, sharey=True)
    for ax in axes.flat[len(chosen) :]:
        ax.axis("off")
    for ax, c in zip(axes.flat, chosen, strict=False):
        t = np.arange(c.progress.size)
        ax.plot(t, c.progress, color="tab:blue", lw=1.6, label="progress")
        rows_c = selection[selection.episode_index == c.episode_index]
        kept = rows_c[rows_c.kept].frame_index.to_numpy()
        dropped = rows_c[~rows_c.kept].frame_index.to_numpy()
        for f in kept:
            ax.axvspan(f, f + 1, color="tab:green", alpha=0.25, lw=0)
        ax.scatter(kept, c.progress[kept], s=8, color="tab:green", label="kept start", zorder=3)
        ax.scatter(dropped, c.progress[dropped], s=8, color="tab:red", marker="x", label="dropped", zorder=3)
        label = {True: "success", False: "failure", None: "unlabelled"}[c.outcome]
        ax.set_title(f"ep {c.episode_index} ({c.source}, {label})", fontsize=9)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel("frame")
    axes[0, 0].set_ylabel("progress")
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{title} (H={horizon}; green = kept chunk starts)", fontsize=10)
    fig.tight_layout()
    atomic.write_bytes_with(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return path


def _pick(curves: list[Curve], n: int) -> list[Curve]:
    roll = [c for c in curves if c.source == "rollout"]
    succ = [c for c in roll if c.outcome]
    fail = [c for c in roll if not c.outcome]
    out: list[Curve] = []
    while len(out) < n and (succ or fail):
        for pool in (succ, fail):
            if pool and len(out) < n:
                out.append(pool.pop(0))
    demos = [c for c in curves if c.source == "demo"]
    return out + demos[: max(0, n - len(out))]
