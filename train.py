"""ARS-Learn entry point: ``python train.py [stages=[curate]] [curation=privileged] [key=value ...]``.

Checks the config (every stage's part, before anything runs), builds the embedded dataset when the config
asks for one (the data step), runs the stages named in ``cfg.stages`` in order, each writing under its own
subfolder of the run directory and reading only the previous stages' files, then writes ``report.json``
and ``report.md`` at the top of the run directory.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from ars.common.config import ConfigError, register

register()
os.environ.setdefault("SVT_LOG", "1")  # LeRobot's AV1 encoder prints a banner per episode otherwise
log = logging.getLogger("ars_learn")


def validate(cfg: DictConfig) -> None:
    """Check the whole config (the keys every run has, the dataset and curation, then the parts of the
    stages that run); raise ConfigError naming the key."""
    from ars.scoring import run_config as curation_config

    curation_config.validate(cfg)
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
    if (
        "curate" in cfg.stages
        and cfg.curation.scorer.name != "none"
        and cfg.curation.endpoint_check == "quick"
    ):
        from ars.scorers import make_scorer
        from ars.scoring.run_config import check_endpoints, scorer_params

        check_endpoints(make_scorer(cfg.curation.scorer.name, **scorer_params(cfg)))


def _stage(name: str):
    if name == "curate":
        from ars.scoring import stage_curate

        return stage_curate.run
    if name == "train":
        from policy import stage_train

        return stage_train.run
    if name == "evaluate":
        from sim_eval import stage_evaluate

        return stage_evaluate.run
    raise ConfigError(f"stage {name!r} is not available")


def _shared_run_dir(cfg: DictConfig) -> tuple[Path, bool]:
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


@hydra.main(version_base="1.3", config_path="configs", config_name="config")
def main(cfg: DictConfig) -> None:
    from ars.curation.review_store import ReviewStoreError
    from ars.curation.rule_config import RuleError
    from ars.data.curve import CurveError
    from ars.data.trajectory import TrajectoryError
    from ars.scorers import UnknownScorer
    from ars.scoring.errors import ScoringError
    from policy.build import PolicyConfigError
    from policy.chunk_pools import PoolError
    from policy.distributed import DistributedError
    from policy.env_state import EnvStateError
    from policy.sampler import SamplerError
    from sim_eval.libero.runtime import LiberoUnavailable
    from sim_eval.maniskill.banks import BankError
    from sim_eval.maniskill.checkpoint_eval import ResultsError
    from sim_eval.ray_pool import RayEvalError

    try:
        validate(cfg)
        run_dir, is_main = _shared_run_dir(cfg)
        if is_main:
            preflight(cfg)
        results = {}
        if "curate" in cfg.stages and is_main:
            from sim_eval import dataset_build

            dataset_build.build(cfg)  # may point dataset roots at rendered copies: resolve after it
        resolved = OmegaConf.to_container(cfg, resolve=True)
        resolved["run_dir"] = str(run_dir)
        for name in cfg.stages:
            log.info("stage %s -> %s", name, run_dir / name)
            results[name] = _stage(name)(cfg, run_dir)
            if name == "curate" and cfg.curation.export_rabc and is_main:
                from policy.lerobot_weights import export_datasets

                datasets = OmegaConf.to_container(cfg.dataset.datasets, resolve=True)
                results[name]["rabc"] = [str(p) for p in export_datasets(run_dir, datasets)]
        if cfg.baseline == "vanilla" and {"train", "evaluate"} <= set(cfg.stages) and is_main:
            from sim_eval import vanilla_baseline

            log.info("baseline vanilla -> %s", run_dir / vanilla_baseline.FOLDER)
            results["vanilla baseline"] = vanilla_baseline.run(cfg, run_dir, results["evaluate"])
        if not is_main:
            return
        from ars.reports import run_report

        js, md = run_report.write(run_dir, resolved, results)
    except (
        ConfigError,
        TrajectoryError,
        RuleError,
        CurveError,
        UnknownScorer,
        FileNotFoundError,
        PolicyConfigError,
        PoolError,
        SamplerError,
        DistributedError,
        EnvStateError,
        BankError,
        ResultsError,
        ScoringError,
        RayEvalError,
        LiberoUnavailable,
        ReviewStoreError,
    ) as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print(
            "interrupted: finished episodes are cached (scores, demo data); rerun the same command to resume",
            file=sys.stderr,
        )
        sys.exit(130)
    print(f"report: {md}\n        {js}")
    if "curate" in results:
        r = results["curate"]
        ratio = "null" if r["retained_ratio"] is None else f"{r['retained_ratio']:.3f}"
        print(f"curation: retained_ratio={ratio} -> {run_dir / 'curate' / 'selection.parquet'}")
        if r.get("plot"):
            print(f"plot:   {r['plot']}")
    if "train" in results:
        r = results["train"]
        ckpts = run_dir / "train" / "checkpoints"
        print(f"train: {r['steps']} steps, final loss {r['final_loss']:.4f} -> {ckpts}")
    if "evaluate" in results and results["evaluate"]["best"]:
        b = results["evaluate"]["best"]
        print(f"evaluate: best checkpoint step {b['step']}, success rate {b['success_rate']:.2f}")
        last = results["evaluate"]["checkpoints"][-1]
        print(f"evaluate: final checkpoint step {last['step']}, success rate {last['success_rate']:.2f}")
    if "evaluate" in results and results["evaluate"].get("next"):
        r = results["evaluate"]
        plan = f", plan {r['plan']}" if r["plan"] else ""
        print(f"real robot: session {r['session']} in {r['db']}{plan}")
        print(f"next:   {r['next']}")
    if "curate" in results and results["curate"].get("rabc"):
        print(f"RA-BC:  {', '.join(results['curate']['rabc'])} (lerobot-train --sample_weighting.type=rabc)")
    if "vanilla baseline" in results and results["vanilla baseline"]["checkpoints"]:
        last = results["vanilla baseline"]["checkpoints"][-1]
        v = "n/a" if last["vanilla"] is None else f"{last['vanilla']:.2f}"
        print(f"baseline: vanilla BC on every chunk, final checkpoint success rate {v} (same states)")


if __name__ == "__main__":
    main()
