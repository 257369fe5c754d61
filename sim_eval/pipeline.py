"""The curate -> train -> evaluate pipeline of ``python train.py`` / ``ars-train``, below its entry point.

:func:`run` checks the config (every stage's part, before anything runs), runs the preflight checks (no
data needed: features, the scorer's endpoint), builds the embedded dataset when the config asks for one
(the data step), runs the stages named in ``cfg.stages`` in order (each writing under its own subfolder of
the run directory and reading only the previous stages' files), the vanilla baseline when asked, and
writes ``report.json`` / ``report.md``. :func:`main` is the whole command: it prints a named error
(:class:`ars.common.errors.ArsError`) as one line and returns 2; anything else is a bug and keeps its
traceback. ``train.py`` and the ``ars-train`` console command are its Hydra mains.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from ars.common.config import STAGES, ConfigError
from ars.common.errors import ArsError

log = logging.getLogger("ars_learn")


def validate(cfg: DictConfig) -> None:
    """Check the whole config (the keys every run has, the dataset and curation, then the parts of the
    stages that run); raise ConfigError naming the key."""
    from ars.scoring import run_config as curation_config

    curation_config.validate(cfg)  # with the keys every run has: stages are checked against STAGES
    if "train" in cfg.stages:
        from policy import run_config as train_config

        train_config.validate(cfg)
    if "evaluate" in cfg.stages:
        from sim_eval import run_config as eval_config

        eval_config.validate(cfg)


def preflight(cfg: DictConfig) -> None:
    """The checks that need no data, before the data step: the features the scorer and policy will read
    (against the datasets' metadata, or what the generator of data still to build declares), then the
    scorer's endpoint (seconds), so a wrong URL or key never waits for minutes of data generation."""
    from sim_eval import feature_check

    if "curate" in cfg.stages or "train" in cfg.stages:
        feature_check.check(cfg)
    c = cfg.curation
    if "curate" in cfg.stages and c.scorer.name != "none" and c.endpoint_check == "quick":
        from ars.scorers import make_scorer
        from ars.scoring.executor import check_endpoints
        from ars.scoring.run_config import scorer_params

        check_endpoints(make_scorer(c.scorer.name, **scorer_params(cfg)))


def shared_run_dir(cfg: DictConfig) -> tuple[Path, bool]:
    """(run directory, is main process). Under ``accelerate launch`` / ``torchrun`` every rank uses rank
    0's run directory (Hydra's timestamped folder may differ by a second between ranks), and only the
    train stage may run: curation and evaluation are single-process jobs, run before and after."""
    from policy.distributed import launched_world_size, process_state

    if launched_world_size() == 1:
        return Path(cfg.run_dir), True
    extra = [s for s in cfg.stages if s != "train"]
    if extra:
        raise ConfigError(
            f"under several processes only stages=[train] runs (got {list(cfg.stages)}): run "
            "`python train.py stages=[curate]` first, then `accelerate launch --num_processes N train.py "
            "stages=[train] curate.from_run=RUN`, then `python train.py stages=[evaluate] eval.from_run=RUN`"
        )
    from accelerate.utils import broadcast_object_list

    state = process_state((cfg.policy.params or {}).get("device"))
    shared = broadcast_object_list([str(cfg.run_dir)], from_process=0)[0]
    return Path(shared), state.is_main_process


def run(cfg: DictConfig) -> tuple[Path, dict[str, Any], tuple[Path, Path] | None]:
    """Run the configured pipeline: (run directory, the stages' report entries, (report.json, report.md)
    or None on a non-main rank). Raises the named errors of the stages (``ArsError``)."""
    validate(cfg)
    run_dir, is_main = shared_run_dir(cfg)
    if is_main:
        preflight(cfg)
    results: dict[str, Any] = {}
    if "curate" in cfg.stages and is_main:
        from sim_eval.datagen import dataset_build

        dataset_build.build(cfg)  # may point dataset roots at rendered copies: resolve after it
    if "evaluate" in cfg.stages and is_main:
        from sim_eval import stage_evaluate

        stage_evaluate.check_inputs(cfg)  # the bank the data step may have written, before any stage runs
    resolved = OmegaConf.to_container(cfg, resolve=True)
    resolved["run_dir"] = str(run_dir)
    for name in cfg.stages:
        log.info("stage %s -> %s", name, run_dir / name)
        results[name] = STAGES.get(name)(cfg, run_dir)
        if name == "curate" and cfg.curation.export_rabc and is_main:
            from policy.lerobot_weights import export_datasets

            datasets = OmegaConf.to_container(cfg.dataset.datasets, resolve=True)
            results[name]["rabc"] = [str(p) for p in export_datasets(run_dir, datasets)]
    if cfg.baseline == "vanilla" and {"train", "evaluate"} <= set(cfg.stages) and is_main:
        from sim_eval import vanilla_baseline

        log.info("baseline vanilla -> %s", run_dir / vanilla_baseline.FOLDER)
        results["vanilla baseline"] = vanilla_baseline.run(cfg, run_dir, results["evaluate"])
    if not is_main:
        return run_dir, results, None
    from ars.reports import run_report

    return run_dir, results, run_report.write(run_dir, resolved, results)


def summary_lines(run_dir: Path, results: dict[str, Any], report: tuple[Path, Path]) -> list[str]:
    """What the command prints when the run has finished: the report and each stage's headline."""
    js, md = report
    out = [f"report: {md}", f"        {js}"]
    if "curate" in results:
        r = results["curate"]
        ratio = "null" if r["retained_ratio"] is None else f"{r['retained_ratio']:.3f}"
        out.append(f"curation: retained_ratio={ratio} -> {run_dir / 'curate' / 'selection.parquet'}")
        if r.get("plot"):
            out.append(f"plot:   {r['plot']}")
    if "train" in results:
        r = results["train"]
        ckpts = run_dir / "train" / "checkpoints"
        out.append(f"train: {r['steps']} steps, final loss {r['final_loss']:.4f} -> {ckpts}")
    if "evaluate" in results and results["evaluate"]["best"]:
        b = results["evaluate"]["best"]
        out.append(f"evaluate: best checkpoint step {b['step']}, success rate {b['success_rate']:.2f}")
        last = results["evaluate"]["checkpoints"][-1]
        out.append(f"evaluate: final checkpoint step {last['step']}, success rate {last['success_rate']:.2f}")
    if "evaluate" in results and results["evaluate"].get("next"):
        r = results["evaluate"]
        plan = f", plan {r['plan']}" if r["plan"] else ""
        out.append(f"real robot: session {r['session']} in {r['db']}{plan}")
        out.append(f"next:   {r['next']}")
    if "curate" in results and results["curate"].get("rabc"):
        rabc = ", ".join(results["curate"]["rabc"])
        out.append(f"RA-BC:  {rabc} (lerobot-train --sample_weighting.type=rabc)")
    if "vanilla baseline" in results and results["vanilla baseline"]["checkpoints"]:
        last = results["vanilla baseline"]["checkpoints"][-1]
        v = "n/a" if last["vanilla"] is None else f"{last['vanilla']:.2f}"
        out.append(f"baseline: vanilla BC on every chunk, final checkpoint success rate {v} (same states)")
    return out


def main(cfg: DictConfig) -> int:
    """The whole command on a composed config: 0 when it finished, 2 on a named error (printed as one line
    that says what to fix), 130 when interrupted (finished work is cached; the same command resumes)."""
    os.environ.setdefault("SVT_LOG", "1")  # LeRobot's AV1 encoder prints a banner per episode otherwise
    try:
        run_dir, results, report = run(cfg)
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "interrupted: finished episodes are cached (scores, demo data); rerun the same command to resume",
            file=sys.stderr,
        )
        return 130
    if report is not None:
        print("\n".join(summary_lines(run_dir, results, report)))
    return 0


def hydra_job(cfg: DictConfig) -> None:
    """One Hydra job (a single run, or one job of a ``-m`` sweep): exits with :func:`main`'s code when it is
    not 0, so a failed job fails the sweep. Its wall-clock start and end go to ``<run_dir>/job_timing.json``
    (how a grid's schedule is judged: ``sim_eval.grid_timing``)."""
    import time

    start = time.time()
    code = main(cfg)
    if os.environ.get("RANK", "0") == "0":
        from ars.common import atomic
        from sim_eval.grid_timing import JOB_TIMING

        timing = {"start": start, "end": time.time(), "pid": os.getpid(), "exit_code": code}
        atomic.write_json(Path(str(cfg.run_dir)) / JOB_TIMING, timing)
    if code:
        sys.exit(code)


def console_main() -> None:
    """``ars-train [key=value ...]``: the same command as ``python train.py``."""
    import hydra

    from ars.common.config import REPO_ROOT, register

    register()
    hydra.main(version_base="1.3", config_path=str(REPO_ROOT / "configs"), config_name="config")(hydra_job)()
