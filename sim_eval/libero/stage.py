"""The evaluate stage with ``eval.kind=libero``: every checkpoint of this run on a LIBERO suite.

A Hydra multirun then runs the whole `tab:libero` protocol, one job per method and seed, on any launcher
(``hydra/launcher=local`` for joblib, ``hydra/launcher=slurm`` for submitit):

    python train.py -m experiment=libero_long_bc curation=vanilla,privileged seed=0,1,2 hydra/launcher=slurm
    python -m sim_eval.aggregate results=results/libero_long

Checkpoints whose step is a multiple of ``eval.libero.every``, and the last one, are evaluated into
``<results>/<curation.name>/seed_<seed>/step_<n>.json`` (with the run's retained ratio), resumably: a
finished checkpoint is read back, a half-finished one resumes at its next rollout. Writes
``<run>/evaluate/summary.json`` (per checkpoint mean success, best checkpoint: highest mean success, ties
to the earliest step) and ``<run>/evaluate/success.png``. Rates are fractions 0..1.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sim_eval.checkpoint_results import best_checkpoint
from sim_eval.eval_inputs import EvalInputs
from sim_eval.run_files import (
    checkpoint_steps,
    checkpoints_dir,
    curated_dir,
    finished_checkpoints,
    retained_ratio,
)


def run(cfg: EvalInputs, run_dir: Path) -> dict[str, Any]:
    from sim_eval.aggregate import plot
    from sim_eval.libero.checkpoint_eval import CheckpointEval, evaluate_local
    from sim_eval.libero.runtime import prepare
    from sim_eval.libero.settings import from_eval

    e, lib = cfg.eval, cfg.eval.libero
    prepare()
    ckdir = checkpoints_dir(cfg, run_dir)
    found = finished_checkpoints(ckdir)
    method, seed = str(cfg.method), int(cfg.seed)
    out = Path(run_dir) / "evaluate"
    results_root = Path(lib.results) if lib.results else out / "libero"
    where = results_root / method / f"seed_{seed}"
    extra = {"retained": retained_ratio(curated_dir(cfg, run_dir)), "run": str(run_dir)}
    steps = checkpoint_steps(sorted(found), lib.every, e.checkpoints)
    settings = from_eval(e)
    items = [CheckpointEval(found[s], where, method, seed, s, extra) for s in steps]
    if e.executor == "ray":
        from sim_eval.libero.ray_sweep import run_all

        results = run_all(cfg.ray, settings, items, cfg.progress_bars)
    else:
        results = [evaluate_local(i, settings, lib.workers, cfg.progress_bars)[0] for i in items]
    checkpoints = [
        {"step": r["step"], "episodes": r["n_rollouts"], "success_rate": r["mean_success"]} for r in results
    ]
    best = best_checkpoint(
        [{**c, "checkpoint": str(found[c["step"]])} for c in checkpoints if c["success_rate"] is not None]
    )
    png = plot({method: {seed: results}}, out / "success.png") if results else None
    summary = {
        "kind": "libero",
        "suite": settings.suite.name,
        "results": str(where),
        "checkpoints": checkpoints,
        "task_success": {str(r["step"]): r["task_success"] for r in results},
        "best": best,
        "rollouts_per_task": lib.rollouts,
        "seed": e.seed,
        "plot": str(png) if png else None,
    }
    from ars.common import atomic

    atomic.write_json(out / "summary.json", summary)
    return {**summary, "markdown": _markdown(summary)}


def _markdown(s: dict[str, Any]) -> str:
    lines = [
        f"LIBERO {s['suite']}: {s['rollouts_per_task']} rollouts per task per checkpoint "
        f"(evaluation seed {s['seed']}); results in `{s['results']}`.",
        "",
        "| step | rollouts | mean success |",
        "|---|---|---|",
    ]
    lines += [f"| {c['step']} | {c['episodes']} | {c['success_rate']:.3f} |" for c in s["checkpoints"]]
    if s["best"]:
        lines += ["", f"Best checkpoint: step {s['best']['step']} ({s['best']['success_rate']:.3f})."]
    if s["plot"]:
        lines += ["", f"![success vs step]({Path(s['plot']).name})"]
    return "\n".join(lines)
