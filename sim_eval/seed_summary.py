"""Mean ± sample standard deviation of the per-seed best success over a Hydra multirun.

    python train.py -m seed=0,1,2 hydra/launcher=joblib        # one run directory per seed
    python -m sim_eval.seed_summary runs=multirun/<date>/<time>

Reads every ``<runs>/*/report.json`` with an evaluate stage; groups runs by their curation preset;
writes ``<runs>/seed_summary.json``. Rates are fractions 0..1; the standard deviation uses ddof = 1 and
is null for a single seed (`tab:libero` convention).
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit


def aggregate(rows: list[dict]) -> dict[str, dict]:
    """rows: {"method", "seed", "best", "final"} -> per method mean/std of best and final (pure)."""
    out: dict[str, dict] = {}
    for method in sorted({r["method"] for r in rows}):
        rs = sorted((r for r in rows if r["method"] == method), key=lambda r: r["seed"])
        best = [r["best"] for r in rs]
        final = [r["final"] for r in rs]
        out[method] = {
            "n_seeds": len(rs),
            "seeds": [r["seed"] for r in rs],
            "best_mean": statistics.fmean(best),
            "best_std": statistics.stdev(best) if len(best) > 1 else None,
            "final_mean": statistics.fmean(final),
            "final_std": statistics.stdev(final) if len(final) > 1 else None,
        }
    return out


def collect(runs: Path) -> list[dict]:
    rows = []
    for report in sorted(Path(runs).glob("*/report.json")):
        data = json.loads(report.read_text())
        ev = data.get("stages", {}).get("evaluate")
        if not ev or not ev.get("checkpoints"):
            continue
        rows.append(
            {
                "method": data["config"]["curation"]["name"],
                "seed": int(data["config"]["seed"]),
                "best": ev["best"]["success_rate"],
                "final": max(ev["checkpoints"], key=lambda c: c["step"])["success_rate"],
                "run": str(report.parent),
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    a = parse_or_exit(
        argv, {"runs": Arg(str, help="a multirun folder")}, "python -m sim_eval.seed_summary runs=DIR"
    )
    rows = collect(Path(a["runs"]))
    if not rows:
        print(
            f"error: no run with an evaluate stage under {a['runs']} (expected <runs>/*/report.json)",
            file=sys.stderr,
        )
        return 2
    summary = aggregate(rows)
    atomic.write_json(Path(a["runs"]) / "seed_summary.json", {"methods": summary, "runs": rows})
    for m, s in summary.items():
        std = "n/a" if s["best_std"] is None else f"{s['best_std']:.3f}"
        print(f"{m}: best success {s['best_mean']:.3f} ± {std} over {s['n_seeds']} seed(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
