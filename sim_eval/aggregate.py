"""Best-checkpoint reporting over seeds from per-checkpoint result files (`tab:libero` convention).

    python -m sim_eval.aggregate results=DIR

reads ``DIR/<method>/seed_<k>/step_<n>.json`` (each at least ``{"method", "seed", "step",
"task_success": {task: rate}, "mean_success"}``), and for each method and seed takes the checkpoint with
the highest mean success (ties: the earliest step) and the final checkpoint (the largest step found).
Writes ``DIR/summary.json`` with, per method, ``best_mean``, ``best_std``, ``final_mean``, ``final_std``
(sample std, ddof = 1; null over one seed), ``n_seeds`` and the per-seed picks; ``vs_vanilla`` (best
mean minus that of the method named ``vanilla``, when there is one) and ``retained`` (mean over seeds of
the runs' retained chunk ratio, when the result files carry it), plus ``DIR/success_vs_step.png`` (one
panel per method, one line per seed). Rates are fractions 0..1; the printed table shows percentages in the
layout of `tab:libero`.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import ArsError
from sim_eval.seed_summary import aggregate

BASELINE = "vanilla"
_SEED = re.compile(r"^seed_(\d+)$")
_STEP = re.compile(r"^step_(\d+)\.json$")


class ResultError(ArsError, ValueError):
    """A malformed result file; the message names the file and the field."""


def check_result(r: dict, where: str, seed: int, step: int) -> dict:
    for key in ("method", "seed", "step", "task_success", "mean_success"):
        if key not in r:
            raise ResultError(f"{where}: missing field {key!r}")
    if int(r["seed"]) != seed or int(r["step"]) != step:
        raise ResultError(
            f"{where}: seed/step {r['seed']}/{r['step']} disagree with the path ({seed}/{step})"
        )
    rates = [*r["task_success"].values(), r["mean_success"]]
    if not all(isinstance(x, int | float) and math.isfinite(x) and 0 <= x <= 1 for x in rates):
        raise ResultError(f"{where}: success rates must be fractions in [0, 1]")
    return r


def per_seed(results: list[dict]) -> dict:
    """One seed's checkpoints -> best (highest mean, earliest among ties) and final (largest step). Pure."""
    best = min(results, key=lambda r: (-r["mean_success"], r["step"]))
    final = max(results, key=lambda r: r["step"])
    return {
        "best": best["mean_success"],
        "best_step": best["step"],
        "final": final["mean_success"],
        "final_step": final["step"],
        "steps": sorted(r["step"] for r in results),
    }


def collect(root: Path) -> dict[str, dict[int, list[dict]]]:
    out: dict[str, dict[int, list[dict]]] = {}
    for method_dir in sorted(p for p in Path(root).iterdir() if p.is_dir()):
        for seed_dir in sorted(method_dir.iterdir()):
            m = _SEED.match(seed_dir.name)
            if not (m and seed_dir.is_dir()):
                continue
            for f in sorted(seed_dir.iterdir()):
                s = _STEP.match(f.name)
                if not s:
                    continue
                try:
                    r = json.loads(f.read_text())
                except json.JSONDecodeError as e:
                    raise ResultError(f"{f}: not JSON ({e})") from None
                check_result(r, str(f), int(m.group(1)), int(s.group(1)))
                out.setdefault(method_dir.name, {}).setdefault(int(m.group(1)), []).append(r)
    return out


def summarize(found: dict[str, dict[int, list[dict]]]) -> dict:
    rows, picks = [], {}
    for method, seeds in found.items():
        for seed, results in sorted(seeds.items()):
            p = per_seed(results)
            picks.setdefault(method, {})[str(seed)] = p
            rows.append({"method": method, "seed": seed, "best": p["best"], "final": p["final"]})
    methods = aggregate(rows)
    base = methods.get(BASELINE)
    for method, s in methods.items():
        s["per_seed"] = picks[method]
        s["vs_vanilla"] = s["best_mean"] - base["best_mean"] if base else None
        kept = [
            r["retained"] for rs in found[method].values() for r in rs[:1] if r.get("retained") is not None
        ]
        s["retained"] = sum(kept) / len(kept) if kept else None
    return methods


def plot(found: dict[str, dict[int, list[dict]]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(found)
    fig, axes = plt.subplots(1, n, figsize=(4.5 * n, 3.2), squeeze=False)
    for ax, (method, seeds) in zip(axes[0], found.items(), strict=True):
        for seed, results in sorted(seeds.items()):
            rs = sorted(results, key=lambda r: r["step"])
            ax.plot(
                [r["step"] for r in rs],
                [r["mean_success"] for r in rs],
                marker="o",
                ms=3,
                label=f"seed {seed}",
            )
        ax.set_title(method, fontsize=10)
        ax.set_xlabel("step")
        ax.set_ylabel("mean success")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out = atomic.write_bytes_with(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return out


def _pm(mean: float, std: float | None) -> str:
    return f"{100 * mean:.1f} ± {'n/a' if std is None else f'{100 * std:.1f}'}"


def table(summary: dict) -> str:
    """The `tab:libero` layout in percent: best-checkpoint success, gain over vanilla, retained, final."""
    cols = f"{'success (%)':>14s} {'vs vanilla':>10s} {'retained (%)':>12s} {'final (%)':>14s}"
    lines = [f"{'method':24s} {cols} seeds"]
    for m, s in summary.items():
        vs = "---" if s["vs_vanilla"] is None or m == BASELINE else f"{100 * s['vs_vanilla']:+.1f}"
        kept = "n/a" if s["retained"] is None else f"{100 * s['retained']:.1f}"
        lines.append(
            f"{m:24s} {_pm(s['best_mean'], s['best_std']):>14s} {vs:>10s} {kept:>12s} "
            f"{_pm(s['final_mean'], s['final_std']):>14s} {s['n_seeds']}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    a = parse_or_exit(
        argv,
        {"results": Arg(str, help="folder of <method>/seed_<k>/step_<n>.json")},
        "python -m sim_eval.aggregate results=DIR",
    )
    root = Path(a["results"])
    if not root.is_dir():
        print(f"error: results={root} is not a folder", file=sys.stderr)
        return 2
    try:
        found = collect(root)
    except ResultError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not found:
        print(f"error: no <method>/seed_<k>/step_<n>.json under {root}", file=sys.stderr)
        return 2
    summary = summarize(found)
    atomic.write_json(root / "summary.json", summary)
    png = plot(found, root / "success_vs_step.png")
    print(table(summary))
    print(f"summary: {root / 'summary.json'}\nplot:    {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
