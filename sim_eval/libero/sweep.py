"""Evaluate every checkpoint of every training run on LIBERO, once, optionally as they appear.

    python -m sim_eval.libero.sweep runs=multirun/<date>/<time> results=DIR [watch=true poll_s=300]
        [every=2000] [rollouts=100 workers=4 ...as sim_eval.libero.evaluate]
    python -m sim_eval.aggregate results=DIR

Finds runs by their Hydra config (``<run>/.hydra/config.yaml``: the curation preset is the method, plus
``seed``) and their finished checkpoints (``<run>/train/checkpoints/<step>/pretrained_model``; the trainer
renames a checkpoint into place only when it is complete). Checkpoints at multiples of ``every``, and
each run's last one, are evaluated into ``DIR/<method>/seed_<k>/step_<n>.json``; one that has its result
file is never evaluated again, and a half-finished one resumes at its next rollout, so the sweep is safe
to stop and restart.
With ``watch=true`` it keeps polling for new checkpoints (a scheduled evaluator beside training).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ars.common.cli_args import Arg, check_once, parse_or_exit
from ars.common.errors import ArsError
from sim_eval.run_files import checkpoint_steps, finished_checkpoints, retained_ratio


@dataclass(frozen=True)
class Pending:
    method: str
    seed: int
    step: int
    checkpoint: Path  # the pretrained_model folder

    def out(self, results: Path) -> Path:
        return Path(results) / self.method / f"seed_{self.seed}"


def run_identity(run: Path) -> tuple[str, int] | None:
    """(method, seed) of a run from its Hydra config, None when it has none yet."""
    cfg = run / ".hydra" / "config.yaml"
    if not cfg.is_file():
        return None
    import yaml

    c = yaml.safe_load(cfg.read_text()) or {}
    return str((c.get("curation") or {}).get("name", "unknown")), int(c.get("seed", 0))


def pending(runs: Path, results: Path, every: int) -> list[Pending]:
    """Finished checkpoints without a result file, in (method, seed, step) order: steps that are
    multiples of ``every``, and each run's last finished checkpoint (the final-checkpoint diagnostic;
    while training goes on, that is the newest one so far)."""
    out = []
    for ckpts in sorted(Path(runs).glob("**/train/checkpoints")):
        ident = run_identity(ckpts.parent.parent)
        if ident is None:
            continue
        found = finished_checkpoints(ckpts)
        for step in checkpoint_steps(sorted(found), every, "all"):
            p = Pending(ident[0], ident[1], step, found[step])
            if not (p.out(results) / f"step_{step}.json").is_file():
                out.append(p)
    return sorted(out, key=lambda p: (p.method, p.seed, p.step))


def run_of(p: Pending) -> Path:
    return p.checkpoint.parents[3]  # <run>/train/checkpoints/<step>/pretrained_model


def training_done(run: Path) -> bool:
    """The train stage writes ``<run>/train/summary.json`` after its last checkpoint."""
    return (run / "train" / "summary.json").is_file()


def aggregate_finished(runs: Path, results: Path, every: int, aggregated: set[Path]) -> bool:
    """Aggregate ``results`` (``python -m sim_eval.aggregate``) when some run has finished training
    (``train/summary.json``), has a result for every checkpoint, and is not in ``aggregated`` yet (it is
    added); True when it did. Called on every poll of a watcher, so a run whose training ends after its
    last checkpoint was evaluated, or one found finished after a restart, is aggregated too."""
    todo = pending(runs, results, every)
    busy = {run_of(p) for p in todo}
    new = [
        ck.parent.parent
        for ck in sorted(Path(runs).glob("**/train/checkpoints"))
        if ck.parent.parent not in aggregated
        and ck.parent.parent not in busy
        and training_done(ck.parent.parent)
    ]
    if not new:
        return False
    from sim_eval import aggregate

    aggregated.update(new)
    print(f"{len(new)} run(s) fully evaluated ({', '.join(str(r) for r in new)}): aggregating {results}")
    return aggregate.main([f"results={results}"]) == 0


def ray_config(overrides: list[str]) -> Any:
    """The ``ray`` group composed with ``overrides`` (``ray=cluster``, ``ray.address=auto``, ...),
    checked for evaluation; raises ConfigError naming the key (an unknown ``ray=`` option lists the known
    ones)."""
    from hydra.errors import HydraException, MissingConfigException

    from ars.common.config import ConfigError, compose
    from ars.common.ray_cluster import validate_ray

    try:
        cfg = compose(overrides).ray
    except MissingConfigException as e:
        given = next((o for o in overrides if o.startswith("ray=")), " ".join(overrides))
        known = ", ".join(sorted(e.options or [])) or "none"
        raise ConfigError(f"{given}: no such ray option; known options: {known}") from None
    except HydraException as e:
        raise ConfigError(f"{' '.join(overrides)}: {e}") from None
    validate_ray(cfg, "eval")
    return cfg


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    from ars.common.cli_args import ArgError
    from ars.common.config import ConfigError
    from sim_eval.libero.runtime import prepare
    from sim_eval.libero.settings import DEFAULT_BLOCK, LiberoSettings, settings_args

    ray_overrides = [t for t in argv if t.startswith(("ray=", "ray."))]
    argv = [t for t in argv if t not in ray_overrides]
    spec = {
        "runs": Arg(str, help="a folder of training runs (e.g. a Hydra multirun)"),
        "results": Arg(str, help="where <method>/seed_<k>/step_<n>.json go"),
        "watch": Arg(bool, False, "keep polling for new checkpoints"),
        "poll_s": Arg(float, 300.0, "seconds between polls with watch=true"),
        "every": Arg(int, 2000, "evaluate checkpoints whose step is a multiple of this"),
        **settings_args(rollouts=100, seed=1000, what="evaluation"),
        "workers": Arg(int, 1, "worker processes (executor=local)"),
        "executor": Arg(str, "local", "local worker processes, or Ray actors", ("local", "ray")),
        "block": Arg(int, DEFAULT_BLOCK, "rollouts per unit of work on Ray (one task, consecutive inits)"),
    }
    usage = (
        "python -m sim_eval.libero.sweep runs=DIR results=DIR [watch=true] "
        "[executor=ray [ray=local|cluster] [ray.address=auto] [ray.eval.actors=N] ...]"
    )
    a = parse_or_exit(argv, spec, usage)
    runs, results = Path(a["runs"]), Path(a["results"])
    if not runs.is_dir():
        print(f"error: runs={runs} is not a folder", file=sys.stderr)
        return 2
    try:
        check_once(ray_overrides)
        if ray_overrides and a["executor"] != "ray":
            raise ArgError(f"{' '.join(ray_overrides)}: ray settings need executor=ray")
        settings = LiberoSettings.from_args(a)
        ray_cfg = ray_config(ray_overrides) if a["executor"] == "ray" else None
        prepare()
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    try:
        if ray_cfg is not None:
            return _sweep_ray(a, runs, results, settings, ray_cfg)
        return _sweep_local(a, runs, results, settings)
    except ConfigError as e:  # an unreachable ray.address
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "interrupted: finished rollouts and checkpoints are kept; rerun the same command to go on",
            file=sys.stderr,
        )
        return 130


def _item(p: Pending, results: Path) -> Any:
    from sim_eval.libero.checkpoint_eval import CheckpointEval

    run = run_of(p)
    extra = {"retained": retained_ratio(run), "run": str(run)}
    return CheckpointEval(p.checkpoint, p.out(results), p.method, p.seed, p.step, extra)


def _sweep_local(a: dict, runs: Path, results: Path, settings: Any) -> int:
    from sim_eval.libero.checkpoint_eval import evaluate_local

    aggregated: set[Path] = set()
    while True:
        todo = pending(runs, results, a["every"])
        for p in todo:
            print(f"evaluating {p.method} seed {p.seed} step {p.step}: {p.checkpoint}")
            try:
                r, path = evaluate_local(_item(p, results), settings, a["workers"])
            except ArsError as e:  # a results folder of another run
                print(f"error: {e}", file=sys.stderr)
                return 2
            print(f"  mean success {r['mean_success']:.3f} -> {path}")
        if not a["watch"]:
            print(f"done: {len(todo)} checkpoint(s); next: python -m sim_eval.aggregate results={results}")
            return 0
        aggregate_finished(runs, results, a["every"], aggregated)
        time.sleep(a["poll_s"])


def _sweep_ray(a: dict, runs: Path, results: Path, settings: Any, ray_cfg: Any) -> int:
    """Every pending checkpoint's blocks in flight on one actor pool; with watch=true, new checkpoints
    join the pool as they appear, and a run is aggregated once its training ended and all its checkpoints
    have results. Returns 1 when some checkpoint failed (named on stderr), else 0."""
    from ars.common.progress import progress_bar
    from sim_eval.libero.ray_eval import EvalActor
    from sim_eval.libero.ray_sweep import RaySweep
    from sim_eval.ray_pool import RayEvalError, RayEvaluator

    failed: dict[str, str] = {}
    aggregated: set[Path] = set()
    done = 0
    bar = None
    try:
        with RayEvaluator(ray_cfg, EvalActor) as evaluator:
            bar = progress_bar(total=0, desc=f"LIBERO {settings.suite.name} (Ray)", unit="rollout")
            sweep = RaySweep(evaluator, settings, on_rollouts=bar.update)
            while True:
                outcomes = []
                for p in pending(runs, results, a["every"]):
                    item = _item(p, results)
                    if sweep.is_open(item) or str(item.path) in failed:
                        continue
                    try:
                        outcome = sweep.add(item)
                    except ArsError as e:  # a results folder of another run
                        print(f"error: {e}", file=sys.stderr)
                        return 2
                    if outcome is not None:
                        outcomes.append(outcome)
                    else:
                        print(f"submitted {p.method} seed {p.seed} step {p.step}: {p.checkpoint}")
                bar.total = sweep.queued_rollouts + bar.n
                bar.refresh()
                if sweep.busy:
                    outcomes += sweep.drain(timeout=a["poll_s"] if a["watch"] else None)
                for o in outcomes:
                    if o.error:
                        failed[str(o.item.path)] = o.error
                        print(
                            f"error: {o.item.method} seed {o.item.train_seed} step {o.item.step}: {o.error}"
                        )
                        continue
                    done += 1
                    print(
                        f"  {o.item.method} seed {o.item.train_seed} step {o.item.step}: mean success "
                        f"{o.result['mean_success']:.3f} -> {o.path}"
                    )
                if not a["watch"]:
                    if not sweep.busy:
                        break
                    continue
                aggregate_finished(runs, results, a["every"], aggregated)
                if not sweep.busy:  # nothing in flight: wait for training to write the next checkpoint
                    time.sleep(a["poll_s"])
    except RayEvalError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        if bar is not None:
            bar.close()
    print(
        f"done: {done} checkpoint(s) evaluated on Ray, {len(failed)} failed; next: python -m "
        f"sim_eval.aggregate results={results}"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
