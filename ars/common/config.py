"""Typed schemas of the Hydra config tree, composing it, and the checks every run shares.

Hydra merges the YAML files under ``configs/`` into :class:`Config`, which rejects unknown keys and wrong
types. Values are checked once, before anything runs (``sim_eval.pipeline.validate`` calls them all):
:func:`validate_run` here (keys every run has) and each group's ``validate`` (``ars.scoring.run_config``,
``policy.run_config``, ``sim_eval.run_config``), all raising :class:`ConfigError` naming the key. This
module also holds ``STAGES``, the registry of the stages.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf

from ars.common.errors import ArsError
from ars.common.registry import Registry

REPO_ROOT = Path(__file__).resolve().parents[2]
# The stages a run may list (`stages`): name -> run(cfg, run_dir) -> the stage's report entry. The
# targets are named like Hydra's ``_target_`` strings (imported only when the stage runs), so the registry,
# the one source of the stage names, sits with the schema that checks ``stages``.
STAGES: Registry[Any] = Registry("stage", "stages")
STAGES.register("curate", lazy="ars.scoring.stage_curate:run")
STAGES.register("train", lazy="policy.stage_train:run")
STAGES.register("evaluate", lazy="sim_eval.stage_evaluate:run")


class ConfigError(ArsError, ValueError):
    """A bad config value; the message names the key and what is accepted."""


@dataclass
class PathsCfg:
    data_dir: str = MISSING  # datasets built by the project (the embedded demo data)
    cache_dir: str = MISSING  # score cache shared by runs


@dataclass
class DatasetEntry:
    name: str = MISSING  # unique, used in file names
    repo_id: str = MISSING
    root: str = MISSING  # folder of a LeRobotDataset v3
    source: str = "rollout"  # demo | rollout | table (per-episode 'source' column of outcome.table)


@dataclass
class OutcomeCfg:
    kind: str = "feature"  # none | feature | table
    feature: str = "next.success"
    table: str = "ars_episodes.parquet"
    column: str = "outcome"


@dataclass
class BuildCfg:
    kind: str = (
        "none"  # none | maniskill_demo (train.py builds it if absent) | maniskill_benchmark (beforehand)
    )
    out: str = ""
    n_demos: int = 20
    n_rollouts: int = 40
    seed: int = 0
    image_size: int = 128
    render_workers: int = 2  # processes that render the camera on demand for a visual scorer (benchmark data)


@dataclass
class DatasetCfg:
    name: str = MISSING
    camera: str = "observation.images.main"
    datasets: list[DatasetEntry] = field(default_factory=list)
    outcome: OutcomeCfg = field(default_factory=OutcomeCfg)
    build: BuildCfg = field(default_factory=BuildCfg)
    max_episodes: int | None = None  # score only the first N episodes of each dataset
    # ARS's in-context references for this data's task (curation=ars_ref reads it): a references file
    # (ars/agent/references.py) or from_demos (images drawn from the demo set, ars/scoring/demo_references.py)
    references: str | None = None
    # Shorthand for a lab's own data (fills `datasets`; giving both forms is an error): LeRobot v3 roots
    demos: str | None = None  # teleoperated demonstrations (source demo)
    rollouts: str | None = None  # policy rollouts (source rollout)
    # A progress model trained on this data (python -m ars.distill): what curation=distilled / cascade
    # read when curation.scorer.params.model is not given (the benchmark data's is built by make benchmark)
    progress_model: str | None = None


@dataclass
class ScorerCfg:
    name: str = MISSING  # a name of ars.scorers.SCORERS, or none
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class CascadeCfg:
    """``curation.cascade``: the progress model (``curation.scorer``, the ``distilled`` scorer) scores every
    episode; those it is least sure of go to ``teacher`` (ars/scoring/cascade.py)."""

    enabled: bool = False
    teacher: ScorerCfg = field(default_factory=lambda: ScorerCfg(name="none"))  # any scorer and its params
    # the most episodes routed to the teacher, as a share in (0, 1] of the episodes scored (besides the
    # model's labelled episodes, which take the teacher's curves too)
    teacher_share: float = 0.1
    threshold: float | None = None  # only episodes whose mean uncertainty exceeds it; null: least sure first
    labelled: bool = True  # the model's training episodes keep the teacher's curves (cache hits)
    review_queue: bool = True  # curate/review_queue.json: python -m ars.review shows the routed ones first


@dataclass
class CurationCfg:
    name: str = MISSING
    scorer: ScorerCfg = field(default_factory=ScorerCfg)
    rule: str = "zero"  # a name of ars.curation.rule_config.RULES (none, success_only, zero, stage, ...)
    horizon: int = 10
    bins: int = 8
    alpha: float = 0.3
    require_positive: bool = False
    include_tail: bool = False
    # random_keep rule: "zero" (the zero rule's retained ratio on the same curves) or a number in (0, 1]
    random_ratio: int | float | str = "zero"
    random_seed: int | None = None  # random_keep rule: seed of the subset; null: the run's top-level seed
    score_demos: bool = False
    # A method that defines its own training pools (expert_only: {demo: 1, rollout: 0}); null: train.ratio
    train_ratio: dict[str, float] | None = None
    retry_failed: bool = False
    concurrency: int = 1  # episodes scored at once (ARS: requests in flight come from the vlm config too)
    max_runs: int = 2  # a failed episode is retried on reruns until it has been run this many times
    max_infra_runs: int = 5  # ... and until its endpoint failed it in this many runs (unreachable, 5xx)
    min_completion: float = 0.95  # stop before selection when a smaller share of the episodes was scored
    endpoint_check: str = "quick"  # quick: models list + one tiny completion per endpoint first | none
    executor: str = "local"  # local (this process) | ray (actors over a Ray cluster: see the `ray` group)
    lease_ttl_s: float = 600.0  # a worker's episode lease expires this long after its last heartbeat
    plot_episodes: int = 6
    # after curating, also write the RA-BC progress files of stock lerobot-train (curate/lerobot_weights/)
    export_rabc: bool = False
    # A review store (python -m ars.review): its decisions overlay the cached scores, nothing is rescored
    review: str | None = None
    cascade: CascadeCfg = field(default_factory=CascadeCfg)


@dataclass
class RayActorsCfg:
    actors: int = 2  # Ray actors doing the work; each loads its model/scorer once and runs many items
    num_cpus: float = 1.0  # Ray resources each actor asks for
    num_gpus: float = 0.0


@dataclass
class RayCfg:
    """The ``ray`` group: where Ray runs and what each actor asks for (``executor=ray``)."""

    address: str | None = None  # null: start a local Ray; "auto" or "ray://HEAD:10001" joins a cluster
    local_cpus: int | None = None  # a local Ray only: CPUs it may use (null: all of this machine's)
    max_restarts: int = 3  # a lost actor is restarted this many times; its unfinished items run again
    scoring: RayActorsCfg = field(default_factory=RayActorsCfg)
    eval: RayActorsCfg = field(default_factory=RayActorsCfg)


@dataclass
class PolicyCfg:
    name: str = "act_small"  # a name of policy.build.POLICIES
    inputs: str = "state"  # state (robot + environment state) | image (scorer camera + robot state)
    params: dict[str, Any] = field(default_factory=dict)
    state_key: str = "observation.state"
    env_state_keys: list[str] = field(default_factory=list)  # concatenated into observation.environment_state
    # inputs=image: the cameras the policy reads; null: dataset.camera; "all": every camera of the dataset
    cameras: Any = None


@dataclass
class TrainCfg:
    steps: int = 300  # gradient steps (not epochs)
    batch_size: int = 32
    save_every: int = 100
    # Sampling weight per pool: demo:rollout 1:1 is the real-robot protocol; set demo to 0 for the
    # simulation protocol (rollouts only). A pool with a non-zero weight must have kept chunks.
    ratio: dict[str, float] = field(default_factory=lambda: {"demo": 1.0, "rollout": 1.0})
    grad_clip: float = 10.0
    mixed_precision: str | None = None  # no | bf16 | fp16; null: from the policy's dtype (LeRobot's rule)


@dataclass
class CurateRef:
    from_run: str | None = None  # reuse <run>/curate of an earlier run instead of this run's


@dataclass
class LiberoEvalCfg:
    """``eval.kind=libero``: every checkpoint at a multiple of ``every`` (and the last) on a LIBERO suite."""

    suite: str = "libero_10"
    rollouts: int = 100  # per task: 1,000 per checkpoint on libero_10
    tasks: str = "all"  # all, or task ids such as 0,3
    workers: int = 1  # rollout worker processes (eval.executor=local)
    block: int = 10  # rollouts per unit of work on Ray (eval.executor=ray): one task, consecutive inits
    max_steps: int = 0  # control steps per rollout; 0 = the suite's (520 for libero_10)
    videos: int = 2  # rollouts per task saved as video
    image_size: int = 256
    every: int = 2000  # evaluate checkpoints whose step is a multiple of this (the last one always)
    results: str | None = None  # <results>/<curation.name>/seed_<seed>/step_<n>.json; null: <run>/evaluate


@dataclass
class RealRobotEvalCfg:
    """``eval.kind=real_robot``: no simulator; the run writes the trial session for its last checkpoint."""

    db: str = (
        "${oc.env:ARS_REAL_ROBOT_DB,${paths.data_dir}/real_robot/trials.db}"  # SQLite file or postgresql URL
    )
    session: str | None = None  # configuration name of the session; null: <curation.name>_seed<seed>
    trials: int = 200  # planned complete-task trials (sec:realrobot)
    task: str = "screw_fastening"  # selects the telemetry limits (configs/real_robot/limits.yaml)
    # a baseline to alternate with in a blind interleaved plan: its run directory, its checkpoint folder, or
    # the configuration name of a session already in the store; null: no plan
    baseline: str | None = None
    plan: str | None = None  # plan name; null: <session>_vs_<baseline session>
    plan_seed: int = 0
    blind: bool = True


@dataclass
class EvalCfg:
    kind: str = "maniskill"  # a name of sim_eval.stage_evaluate.EVAL_KINDS: maniskill, libero, real_robot
    libero: LiberoEvalCfg = field(default_factory=LiberoEvalCfg)
    real_robot: RealRobotEvalCfg = field(default_factory=RealRobotEvalCfg)
    n_episodes: int = 10
    seed: int = 1000  # evaluation seeds are disjoint from the data-generation seeds
    max_steps: int = 120  # control steps per episode (10 Hz)
    n_videos: int = 2  # episodes per checkpoint saved as video
    checkpoints: str = "all"  # all | last
    executor: str = "local"  # local (this machine) | ray (actors of the ray group, any machine)
    block: int = 5  # ManiSkill states per unit of work (Ray, or local workers); LIBERO: eval.libero.block
    workers: int = (
        1  # ManiSkill, eval.executor=local: processes evaluating blocks of states (1: this process)
    )
    from_run: str | None = None  # stages=[evaluate]: evaluate <from_run>/train/checkpoints
    bank: str | None = None  # a bank of held-out states (sim_eval/maniskill/banks.py); null: n_episodes seeds
    results: str | None = None  # also write <results>/<curation.name>/seed_<seed>/step_<n>.json (aggregate)


@dataclass
class Config:
    stages: list[str] = field(default_factory=lambda: ["curate"])
    seed: int = 0
    run_dir: str = MISSING
    progress_bars: bool = True
    paths: PathsCfg = field(default_factory=PathsCfg)
    dataset: DatasetCfg = field(default_factory=DatasetCfg)
    curation: CurationCfg = field(default_factory=CurationCfg)
    policy: PolicyCfg = field(default_factory=PolicyCfg)
    train: TrainCfg = field(default_factory=TrainCfg)
    curate: CurateRef = field(default_factory=CurateRef)
    eval: EvalCfg = field(default_factory=EvalCfg)
    # baseline=vanilla: also train and evaluate a policy on every chunk in the same run (the report puts it
    # beside the curated one); doubles the training cost. null: no baseline.
    baseline: str | None = None
    ray: RayCfg = field(default_factory=RayCfg)
    vlm: Any = None  # the `vlm` group: an endpoint (ars/vlm/config.py) or sim_oracle; needed by curation=ars*


def register() -> None:
    """Register the schema with Hydra and the ``ars_root`` resolver (the repository folder)."""
    if not OmegaConf.has_resolver("ars_root"):
        OmegaConf.register_new_resolver("ars_root", lambda: str(REPO_ROOT))
    ConfigStore.instance().store(name="ars_schema", node=Config)


def compose(overrides: list[str]) -> Any:
    """The project's Hydra config composed in-process (no run directory is created), for the module CLIs
    (``python -m ars.score``) and the tests. Raises Hydra's errors for unknown options."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    register()
    with initialize_config_dir(config_dir=str(REPO_ROOT / "configs"), version_base="1.3"):
        return hydra_compose(config_name="config", overrides=overrides)


def check_choice(key: str, value: str, choices: tuple[str, ...]) -> None:
    """Raise ConfigError naming ``key`` when ``value`` is not one of ``choices``."""
    if value not in choices:
        raise ConfigError(f"{key}={value!r} is not valid; choose one of: {', '.join(choices)}")


def missing_keys(node: Any, prefix: str = "") -> list[str]:
    """Keys whose value is ``???``, without resolving interpolations (``${hydra:...}`` needs a live run)."""
    from omegaconf import DictConfig, ListConfig

    keys = list(node.keys()) if isinstance(node, DictConfig) else range(len(node))
    out = []
    for k in keys:
        path = f"{prefix}[{k}]" if isinstance(node, ListConfig) else (f"{prefix}.{k}" if prefix else str(k))
        if OmegaConf.is_missing(node, k):
            out.append(path)
        elif not OmegaConf.is_interpolation(node, k):
            child = node._get_node(k)
            if isinstance(child, DictConfig | ListConfig) and not child._is_none():
                out += missing_keys(child, path)
    return out


def validate_run(cfg: Any) -> None:
    """Check the keys every run has (no ``???`` left, ``stages``, ``baseline``); raise ConfigError naming
    the key. Each stage checks its own part (``sim_eval.pipeline.validate`` runs them all)."""
    missing = missing_keys(cfg)
    if missing:
        example = missing[0].replace("[", ".").replace("]", "")  # Hydra's override syntax for list items
        raise ConfigError(
            f"missing value for {', '.join(missing)} (set it on the command line: {example}=...)"
        )
    stages = list(cfg.stages)
    if not stages:
        raise ConfigError(f"stages is empty; give some of: {', '.join(STAGES.names())}")
    for s in stages:
        check_choice("stages", s, STAGES.names())
    if len(set(stages)) != len(stages):
        raise ConfigError(f"stages lists a stage twice: {stages}")
    if cfg.baseline not in (None, "vanilla"):
        raise ConfigError(f"baseline={cfg.baseline!r} is not valid; choose vanilla or null")
