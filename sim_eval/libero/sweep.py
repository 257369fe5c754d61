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

from ars.common.cli_args import Arg, parse_or_exit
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


def main(argv: list[str]) -> int:
    from sim_eval.libero.evaluate import evaluate_checkpoint, parse_tasks
    from sim_eval.libero.runtime import LiberoUnavailable, prepare
    from sim_eval.libero.suites import get_suite

    spec = {
        "runs": Arg(str, help="a folder of training runs (e.g. a Hydra multirun)"),
        "results": Arg(str, help="where <method>/seed_<k>/step_<n>.json go"),
        "watch": Arg(bool, False, "keep polling for new checkpoints"),
        "poll_s": Arg(float, 300.0, "seconds between polls with watch=true"),
        "every": Arg(int, 2000, "evaluate checkpoints whose step is a multiple of this"),
        "suite": Arg(str, "libero_10", "LIBERO suite"),
        "rollouts": Arg(int, 100, "rollouts per task"),
        "workers": Arg(int, 1, "worker processes"),
        "seed": Arg(int, 1000, "evaluation seed"),
        "videos": Arg(int, 2, "rollouts per task saved as video"),
        "tasks": Arg(str, "all", "all, or task ids such as 0,3"),
        "max_steps": Arg(int, 0, "control steps per rollout; 0 = the suite's"),
        "image_size": Arg(int, 256, "camera resolution"),
    }
    a = parse_or_exit(argv, spec, "python -m sim_eval.libero.sweep runs=DIR results=DIR [watch=true]")
    runs, results = Path(a["runs"]), Path(a["results"])
    if not runs.is_dir():
        print(f"error: runs={runs} is not a folder", file=sys.stderr)
        return 2
    try:
        suite = get_suite(a["suite"])
        tasks = parse_tasks(a["tasks"])
        prepare()
    except (ValueError, LiberoUnavailable) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    while True:
        todo = pending(runs, results, a["every"])
        for p in todo:
            print(f"evaluating {p.method} seed {p.seed} step {p.step}: {p.checkpoint}")
            run_dir = p.checkpoint.parents[3]  # <run>/train/checkpoints/<step>/pretrained_model
            try:
                r, path = evaluate_checkpoint(
                    p.checkpoint,
                    p.out(results),
                    suite,
                    rollouts=a["rollouts"],
                    tasks=tasks,
                    workers=a["workers"],
                    seed=a["seed"],
                    max_steps=a["max_steps"],
                    videos=a["videos"],
                    image_size=a["image_size"],
                    method=p.method,
                    train_seed=p.seed,
                    step=p.step,
                    extra={"retained": retained_ratio(run_dir), "run": str(run_dir)},
                )
            except ValueError as e:
                print(f"error: {e}", file=sys.stderr)
                return 2
            print(f"  mean success {r['mean_success']:.3f} -> {path}")
        if not a["watch"]:
            print(f"done: {len(todo)} checkpoint(s); next: python -m sim_eval.aggregate results={results}")
            return 0
        time.sleep(a["poll_s"])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
