"""``baseline=vanilla``: beside the curated policy, train and evaluate one on every chunk, in the same run.

The vanilla selection is the curated run's own candidate table with every chunk kept (the rule that
keeps everything on the same candidates), so the comparison changes nothing but the selection: same data,
pools, sampling ratio, steps, seed, initial weights and evaluation states. Written under
``<run_dir>/baseline_vanilla/`` (``curate/selection.parquet``, ``train/``, ``evaluate/``); a rerun
resumes like any run. Returns the report section with both policies' success per checkpoint.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import open_dict

from ars.common import atomic
from sim_eval.run_files import curated_dir

FOLDER = "baseline_vanilla"


def run(cfg: Any, run_dir: Path, curated: dict[str, Any]) -> dict[str, Any]:
    from policy import stage_train
    from sim_eval import stage_evaluate

    sel = pd.read_parquet(curated_dir(cfg, run_dir) / "curate" / "selection.parquet")
    base = Path(run_dir) / FOLDER
    sel["kept"] = True
    atomic.write_parquet(base / "curate" / "selection.parquet", sel)
    b = cfg.copy()
    with open_dict(b):
        b.curate.from_run = None
        b.eval.from_run = None
        b.eval.results = None  # the baseline is not a benchmark row
        b.curation.train_ratio = None
    trained = stage_train.run(b, base)
    evaluated = stage_evaluate.run(b, base)
    rows = _rows(curated, evaluated)
    return {
        "folder": str(base),
        "train_final_loss": trained.get("final_loss"),
        "checkpoints": rows,
        "markdown": _markdown(cfg.curation.name, rows, evaluated),
    }


def _rows(curated: dict, vanilla: dict) -> list[dict]:
    v = {r["step"]: r for r in vanilla["checkpoints"]}
    return [
        {
            "step": r["step"],
            "episodes": r["episodes"],
            "curated": r["success_rate"],
            "vanilla": v[r["step"]]["success_rate"] if r["step"] in v else None,
        }
        for r in curated["checkpoints"]
    ]


def _markdown(method: str, rows: list[dict], vanilla: dict) -> str:
    lines = [
        f"The same training and evaluation on **every** chunk (vanilla BC) beside `{method}`, on the same "
        "held-out initial states:",
        "",
        f"| step | episodes | {method} success | vanilla success |",
        "|---|---|---|---|",
    ]
    for r in rows:
        v = "n/a" if r["vanilla"] is None else f"{r['vanilla']:.2f}"
        lines.append(f"| {r['step']} | {r['episodes']} | {r['curated']:.2f} | {v} |")
    if rows:
        last = rows[-1]
        v = "n/a" if last["vanilla"] is None else f"{last['vanilla']:.2f}"
        lines += ["", f"**Final checkpoint: {method} {last['curated']:.2f}, vanilla {v}.**"]
    return "\n".join(lines)
