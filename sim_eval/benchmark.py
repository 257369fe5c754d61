"""The curation benchmark in one command (``make benchmark``): data, the method x seed grid, the report.

    python -m sim_eval.benchmark [out=outputs/benchmark] [methods=vanilla,...] [seeds=0,1,2] [bank=test]
        [dev=30 test=50] [launcher=local] [HYDRA_OVERRIDE ...]

1. generates (or reuses) the data ``dataset.build`` names (``sim_eval.datagen.benchmark_data``; 300
   rollouts and 300 expert episodes under ``<paths.data_dir>/benchmark``);
2. runs ``python train.py -m experiment=maniskill_curation curation=<methods> seed=<seeds>`` (Hydra's joblib
   launcher: two jobs at once on one machine; ``launcher=slurm`` for a cluster) for the method x seed pairs
   whose final result is missing, so a rerun after a crash resumes and a rerun of a finished grid only
   re-aggregates; each job resumes its own curate/train/evaluate work under ``<out>/runs``;
3. writes the report (``sim_eval.benchmark_report``) under ``out`` (``bank=dev``: under ``out/dev``).
Before the grid, the ``distilled`` and ``cascade`` rows get their progress model, made once per data set
(``sim_eval.benchmark_distill``: render the rollouts' camera, privileged teacher, ``ars.distill`` on 20 %).
Other ``key=value`` tokens are passed to every job as Hydra overrides (e.g. ``train.steps=2000`` for a
quick look); results made with other settings are refused rather than mixed.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from ars.common.cli_args import Arg, ArgError, int_list, parse, split_own
from sim_eval.benchmark_report import METHODS, MODEL_ROWS

OWN = {
    "out": Arg(str, "outputs/benchmark", "where runs/, results/ and the report go"),
    "methods": Arg(str, ",".join(METHODS), "comma-separated methods (curation presets)"),
    "seeds": Arg(str, "0,1,2", "comma-separated training seeds"),
    "bank": Arg(str, "test", "evaluation bank: dev (design iterations) or test (the frozen configuration)"),
    "dev": Arg(int, 30, "dev bank states"),
    "test": Arg(int, 50, "test bank states"),
    "launcher": Arg(str, "local", "Hydra launcher: local (joblib, 2 jobs) or slurm"),
}


def expected_steps(steps: int, save_every: int) -> list[int]:
    """Checkpoint steps a run writes (multiples of save_every, and the last step)."""
    return sorted({*range(save_every, steps + 1, save_every), steps})


def missing_jobs(
    results: Path, methods: list[str], seeds: list[int], steps: list[int]
) -> list[tuple[str, int]]:
    return [
        (m, s)
        for m in methods
        for s in seeds
        if not all((results / m / f"seed_{s}" / f"step_{t}.json").is_file() for t in steps)
    ]


def groups(jobs: list[tuple[str, int]]) -> list[tuple[list[str], list[int]]]:
    """Jobs as few (methods, seeds) grids as the missing pairs allow (one Hydra multirun each)."""
    by_method: dict[str, list[int]] = {}
    for m, s in jobs:
        by_method.setdefault(m, []).append(s)
    grids: dict[tuple[int, ...], list[str]] = {}
    for m, ss in by_method.items():
        grids.setdefault(tuple(ss), []).append(m)
    return [(ms, list(ss)) for ss, ms in grids.items()]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    own_raw, overrides = split_own(argv, tuple(OWN))
    try:
        a = parse([f"{k}={v}" for k, v in own_raw.items()], OWN)
        methods = [m for m in a["methods"].split(",") if m]
        unknown = sorted(set(methods) - set(METHODS))
        if unknown or not methods:
            raise ArgError(f"methods: unknown {unknown or methods}; known methods: {', '.join(METHODS)}")
        seeds = int_list("seeds", a["seeds"], minimum=0)
        if a["bank"] not in ("dev", "test"):
            raise ArgError(f"bank={a['bank']!r}: choose dev or test")
        if a["launcher"] not in ("local", "slurm"):
            raise ArgError(f"launcher={a['launcher']!r}: choose local or slurm")
        bad = [o for o in overrides if "=" not in o]
        if bad:
            raise ArgError(f"argument(s) {bad} are not key=value; own keys: {', '.join(OWN)}")
    except ArgError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from hydra.errors import HydraException

    from ars.common.config import compose
    from sim_eval.datagen.benchmark_data import BenchmarkArgs, build

    try:
        cfg = compose(["experiment=maniskill_curation", *overrides])
    except HydraException as e:
        print(f"error: {e} (other keys are train.py overrides)", file=sys.stderr)
        return 2
    data = Path(cfg.dataset.build.out)
    out = Path(a["out"])
    t0 = t_start = time.perf_counter()
    b = cfg.dataset.build
    sizes = {"rollouts": int(b.n_rollouts), "experts": int(b.n_demos), "dev": a["dev"], "test": a["test"]}
    build(BenchmarkArgs(out=data, seed=int(b.seed), progress=True, **sizes))
    t_data = time.perf_counter() - t0
    root = out if a["bank"] == "test" else out / "dev"  # dev-bank design runs never mix with the test's
    results = root / "results"
    steps = expected_steps(int(cfg.train.steps), int(cfg.train.save_every))
    todo = missing_jobs(results, methods, seeds, steps)
    print(f"benchmark: data ready in {t_data:.0f} s; {len(todo)} of {len(methods) * len(seeds)} jobs to run")
    if any(m in MODEL_ROWS for m, _ in todo):  # their progress model, once for every seed of both rows
        from sim_eval.benchmark_distill import ensure_model

        t0 = time.perf_counter()
        ensure_model(
            data, str(cfg.dataset.camera), int(b.image_size), int(cfg.curation.horizon), int(b.render_workers)
        )
        print(f"benchmark: progress model ready in {time.perf_counter() - t0:.0f} s", flush=True)
    grid_start = time.time()
    for ms, ss in groups(todo):
        cmd = [
            sys.executable,
            str(Path(__file__).resolve().parents[1] / "train.py"),
            "-m",
            "experiment=maniskill_curation",
            f"curation={','.join(ms)}",
            f"seed={','.join(map(str, ss))}",
            f"hydra/launcher={a['launcher']}",
            f"hydra.sweep.dir={root / 'runs'}",
            f"eval.bank={data / 'banks' / (a['bank'] + '.json')}",
            f"eval.results={results}",
            *overrides,
        ]
        print("benchmark: " + " ".join(cmd[1:]), flush=True)
        if subprocess.run(cmd).returncode != 0:
            print("error: a benchmark job failed (see its output above); rerun to resume", file=sys.stderr)
            return 1
    grid_end = time.time()
    from sim_eval import benchmark_report

    code = benchmark_report.main([f"results={results}", f"data={data}", f"out={root}"])
    write_timing(root, data, t_start, t_data, todo, grid_start, grid_end, a["launcher"])
    return code


def launcher_cores(launcher: str) -> int:
    """Jobs the launcher runs at once on this machine (the joblib launcher's ``n_jobs``; 1 for Slurm, whose
    jobs run elsewhere)."""
    if launcher != "local":
        return 1
    from omegaconf import OmegaConf

    path = Path(__file__).resolve().parents[1] / "configs" / "hydra" / "launcher" / "local.yaml"
    return int(OmegaConf.load(path).n_jobs)


def write_timing(
    root: Path,
    data: Path,
    t_start: float,
    t_data: float,
    todo: list,
    grid_start: float,
    grid_end: float,
    launcher: str,
) -> None:
    """``<root>/timing.json`` (a call that ran jobs) or ``<root>/rerun_timing.json`` (one that only
    re-aggregated): the data step, the grid's wall time, each job's start and end and the idle share of
    the cores (``sim_eval.grid_timing``), the report, the whole call; one summary line is printed."""
    import json

    from ars.common import atomic
    from sim_eval import grid_timing

    total = time.perf_counter() - t_start
    manifest = data / "manifest.json"
    t = {
        "total_s": round(total, 2),
        "data_s": round(t_data, 2),
        "data": json.loads(manifest.read_text()).get("seconds") if manifest.is_file() else None,
        "jobs_run": len(todo),
    }
    if not todo:
        atomic.write_json(root / "rerun_timing.json", t)
        print(f"benchmark: nothing to run; re-aggregated in {total:.1f} s", flush=True)
        return
    jobs = grid_timing.read_jobs(root / "runs", since=grid_start)
    t["grid"] = grid_timing.idle_share(jobs, grid_start, grid_end, launcher_cores(launcher))
    t["jobs"] = [{**j, "seconds": round(j["end"] - j["start"], 2)} for j in jobs]
    atomic.write_json(root / "timing.json", t)
    g = t["grid"]
    idle = "n/a" if g["idle_share"] is None else f"{100 * g['idle_share']:.1f} %"
    print(
        f"benchmark: {total / 60:.1f} min in all (data {t_data:.0f} s, grid {g['wall_s'] / 60:.1f} min for "
        f"{g['jobs']} jobs on {g['cores']} cores, idle {idle}) -> {root / 'timing.json'}",
        flush=True,
    )


if __name__ == "__main__":
    sys.exit(main())
