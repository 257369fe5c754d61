"""The dataset and curation parts of a run config, checked and turned into the objects scoring uses.

``validate`` checks the shared keys, ``cfg.dataset`` and ``cfg.curation`` beyond their types and raises
:class:`~ars.common.config.ConfigError` naming the key; the other builders read a validated config.
The curate stage, ``python -m ars.score`` and ``python -m ars.show_episode`` build their catalog, scorer
and rule here, and the mismatch benchmark its scorer and batch settings, so they agree.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from ars.common.config import ConfigError, check_choice, validate_run
from ars.common.errors import MissingInput
from ars.common.ray_cluster import validate_ray
from ars.data.dataset_info import info_features
from ars.data.lerobot_io import OUTCOME_KINDS, SOURCES, DatasetSpec, EpisodeCatalog, OutcomeSpec
from ars.scoring.curate_inputs import CurateInputs

BUILD_KINDS = ("none", "maniskill_demo", "maniskill_benchmark")
EXECUTORS = ("local", "ray")
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def uses_vlm(scorer: str) -> bool:
    """Whether scorer ``scorer`` queries the endpoint of the top-level ``vlm`` group (its registry tag)."""
    from ars.scorers import vlm_scorers

    return scorer in vlm_scorers()


def reads_frames(scorer: str) -> bool:
    """Whether scorer ``scorer`` reads the camera (the VLM scorers and the progress model do)."""
    from ars.scorers import frame_scorers

    return scorer in frame_scorers()


def frames_needed(cfg: CurateInputs) -> bool:
    """Whether the run's scorers read the camera (state and file scorers do not; a cascade's teacher may)."""
    c = cfg.curation
    teacher = c.cascade.teacher.name if c.cascade.enabled else "none"
    return reads_frames(c.scorer.name) or reads_frames(teacher)


def scorer_params(cfg: CurateInputs, references: Path | None = None, scorer: Any = None) -> dict[str, Any]:
    """The params of ``scorer`` (a ``ScorerCfg``; default ``curation.scorer``) as a plain dict; VLM scorers
    also get the top-level ``vlm`` group. ``references=from_demos`` becomes ``references`` (the file
    ``ars.scoring.demo_references`` wrote for this run's data; None before the data is open, when only the
    other params are checked)."""
    scorer = cfg.curation.scorer if scorer is None else scorer
    params = OmegaConf.to_container(scorer.params, resolve=True)
    if params.get("references") == "from_demos":
        params["references"] = None if references is None else str(references)
    if uses_vlm(scorer.name):
        params["vlm"] = OmegaConf.to_container(cfg.vlm, resolve=True) if cfg.get("vlm") else None
    return params


def rule_config(cfg: CurateInputs) -> Any:
    """The ``RuleConfig`` of ``cfg.curation`` (random_keep's seed defaults to the run's ``seed``); raises
    ``RuleError`` naming the key."""
    from ars.curation.rule_config import RuleConfig

    c = cfg.curation
    return RuleConfig(
        c.rule,
        c.horizon,
        c.bins,
        c.alpha,
        c.require_positive,
        c.include_tail,
        random_ratio=c.random_ratio,
        # null: the run's seed, so a seed sweep of random_keep draws a different subset per seed
        random_seed=cfg.seed if c.random_seed is None else c.random_seed,
    )


def open_catalog(cfg: CurateInputs) -> EpisodeCatalog:
    """The episodes of ``cfg.dataset`` (nothing is decoded until a trajectory is opened)."""
    require_built(cfg)
    d = cfg.dataset
    specs = [DatasetSpec(e.name, e.repo_id, Path(e.root), e.source) for e in d.datasets]
    o = d.outcome
    return EpisodeCatalog(specs, d.camera, OutcomeSpec(o.kind, o.feature, o.table, o.column))


def require_built(cfg: CurateInputs) -> None:
    """Raise FileNotFoundError with the command that builds the embedded data when a dataset the project
    generates (``dataset.build.kind``) is not there yet (no ``manifest.json``, which generators write last).
    ``train.py`` builds ``maniskill_demo`` itself before the curate stage; scoring only reads."""
    b = cfg.dataset.build
    manifest = Path(b.out) / "manifest.json"
    if b.kind == "none" or (manifest.is_file() and _same_build(b, manifest)):
        return
    if b.kind == "maniskill_demo":
        how = (
            f"`python -m sim_eval.datagen.demo_data out={b.out} demos={b.n_demos} rollouts={b.n_rollouts} "
            f"seed={b.seed} image_size={b.image_size}` (`python train.py dataset={cfg.dataset.name}` builds "
            "it before curating)"
        )
    else:
        how = (
            f"`python -m sim_eval.datagen.benchmark_data out={b.out} rollouts={b.n_rollouts} "
            f"experts={b.n_demos} seed={b.seed}` (`make demo` and `make benchmark` do)"
        )
    what = "other settings" if manifest.is_file() else "no manifest.json"
    raise MissingInput(f"no {b.kind} data at {b.out} ({what}): generate it first with {how}")


def _same_build(b: Any, manifest: Path) -> bool:
    """Whether the built data matches ``dataset.build`` (sizes, seed, image size). Only ``maniskill_demo``
    records them under ``params``; benchmark data is checked by its generator and the banks."""
    if b.kind != "maniskill_demo":
        return True
    params = json.loads(manifest.read_text()).get("params") or {}
    keys = ("n_demos", "n_rollouts", "seed", "image_size")
    return all(params.get(k) == b[k] for k in keys)


def batch_settings(cfg: CurateInputs, concurrency: int | None = None) -> Any:
    """The ``BatchSettings`` of ``cfg.curation`` (and ``cfg.progress_bars``)."""
    from ars.scoring.batch import BatchSettings

    c = cfg.curation
    return BatchSettings(
        retry_failed=c.retry_failed,
        concurrency=concurrency or c.concurrency,
        max_runs=c.max_runs,
        max_infra_runs=c.max_infra_runs,
        lease_ttl_s=c.lease_ttl_s,
        progress=cfg.progress_bars,
    )


def validate(cfg: Any) -> None:
    """Check the keys every run has (``validate_run``), then ``cfg.dataset`` and ``cfg.curation`` values:
    all a scoring run needs. Raises ConfigError naming the key."""
    from ars.curation.rule_config import RULES, RuleError
    from ars.scorers import SCORERS, ScorerParamsError, make_scorer

    validate_run(cfg)
    expand_shorthand(cfg)
    d = cfg.dataset
    if not d.datasets:
        raise ConfigError(
            "no dataset given: set dataset.demos=ROOT and/or dataset.rollouts=ROOT (LeRobot v3 folders), or "
            "list dataset.datasets entries {name, repo_id, root, source}"
        )
    names = []
    for i, e in enumerate(d.datasets):
        if not _NAME.match(e.name):
            raise ConfigError(f"dataset.datasets[{i}].name={e.name!r}: use letters, digits, _ . - only")
        check_choice(f"dataset.datasets[{i}].source", e.source, SOURCES)
        names.append(e.name)
    if len(set(names)) != len(names):
        raise ConfigError(f"dataset.datasets names must be unique, got {names}")
    check_choice("dataset.outcome.kind", d.outcome.kind, ("auto", *OUTCOME_KINDS))
    resolve_outcome(cfg)
    resolve_camera(cfg)
    _refuse_outcome_use_without_labels(cfg)
    drop_unused_scorer(cfg)
    check_choice("dataset.build.kind", d.build.kind, BUILD_KINDS)
    if d.build.render_workers < 1:
        raise ConfigError(f"dataset.build.render_workers must be >= 1, got {d.build.render_workers}")
    if d.max_episodes is not None and d.max_episodes < 1:
        raise ConfigError(f"dataset.max_episodes must be >= 1 or null, got {d.max_episodes}")
    c = cfg.curation
    check_choice("curation.scorer.name", c.scorer.name, ("none", *sorted(SCORERS)))
    if c.cascade.enabled:
        validate_cascade(cfg)
    if c.scorer.name != "none":
        try:  # building a scorer is cheap; doing it here catches bad params before any data is built
            make_scorer(c.scorer.name, **scorer_params(cfg))
        except ScorerParamsError as e:
            raise ConfigError(str(e)) from None
    check_choice("curation.rule", c.rule, RULES)
    try:
        rule_config(cfg)
    except RuleError as e:
        raise ConfigError(f"curation: {e}") from None
    try:  # concurrency, max_runs, max_infra_runs, lease_ttl_s: checked once, by BatchSettings
        batch_settings(cfg)
    except ValueError as e:
        raise ConfigError(f"curation.{e}") from None
    if not 0.0 <= c.min_completion <= 1.0:
        raise ConfigError(f"curation.min_completion must be in [0, 1], got {c.min_completion}")
    check_choice("curation.endpoint_check", c.endpoint_check, ("quick", "none"))
    check_choice("curation.executor", c.executor, EXECUTORS)
    if c.executor == "ray":
        validate_ray(cfg.ray, "scoring")
    if c.plot_episodes < 0:
        raise ConfigError(f"curation.plot_episodes must be >= 0, got {c.plot_episodes}")


def validate_cascade(cfg: Any) -> None:
    """``curation.cascade``: a progress model first (``curation.scorer.name=distilled``: it gives the
    uncertainty routed on), any other scorer as teacher, settings in range. Raises ConfigError."""
    from ars.curation.cascade_route import CascadeSettingsError, check_settings
    from ars.scorers import SCORERS, ScorerParamsError, make_scorer

    c = cfg.curation
    if c.scorer.name != "distilled":
        raise ConfigError(
            f"curation.cascade.enabled=true needs curation.scorer.name=distilled (the progress model whose "
            f"uncertainty it routes on), got {c.scorer.name!r}: use curation=cascade"
        )
    t = c.cascade.teacher
    teachers = tuple(sorted(n for n in SCORERS if n != "distilled"))
    check_choice("curation.cascade.teacher.name", t.name, teachers)
    try:
        check_settings(c.cascade.teacher_share, c.cascade.threshold)
        make_scorer(t.name, **scorer_params(cfg, scorer=t))
    except CascadeSettingsError as e:
        raise ConfigError(str(e)) from None
    except ScorerParamsError as e:
        raise ConfigError(f"curation.cascade.teacher: {e}") from None


SHORTHAND = {"demos": "demo", "rollouts": "rollout"}


def expand_shorthand(cfg: Any) -> None:
    """``dataset.demos=ROOT`` / ``dataset.rollouts=ROOT`` fill ``dataset.datasets`` (names ``demos``,
    ``rollouts``; repo ids ``local/<name>``). A ``datasets`` entry whose root is still unset (``???``) is a
    placeholder and is replaced; any other entry beside the shorthand is an error (give one form)."""
    d = cfg.dataset
    given = {k: d.get(k) for k in SHORTHAND if d.get(k)}
    if not given:
        return
    real = [i for i, e in enumerate(d.datasets) if not OmegaConf.is_missing(e, "root")]
    if real:
        raise ConfigError(
            f"give either dataset.{'/'.join(given)}=ROOT or dataset.datasets (entries {real} are set), not "
            "both: the shorthand fills dataset.datasets"
        )
    from ars.common.config import DatasetEntry

    d.datasets = [
        DatasetEntry(name=key, repo_id=f"local/{key}", root=str(Path(root).expanduser()), source=src)
        for key, src in SHORTHAND.items()
        if (root := given.get(key))
    ]


def resolve_outcome(cfg: Any) -> None:
    """``dataset.outcome.kind=auto``: ``feature`` when every rollout dataset records ``outcome.feature``
    (LeRobot's ``next.success``) or the project builds the data, else ``none`` (unconditioned scoring)."""
    o = cfg.dataset.outcome
    if o.kind != "auto":
        return
    if cfg.dataset.build.kind != "none":
        o.kind = "feature"
        return
    feats = [info_features(e.root) for e in cfg.dataset.datasets if e.source != "demo"]
    o.kind = "feature" if feats and all(f is not None and o.feature in f for f in feats) else "none"


def _refuse_outcome_use_without_labels(cfg: Any) -> None:
    c = cfg.curation
    if cfg.dataset.outcome.kind != "none":
        return
    fix = (
        "give labels with dataset.outcome.kind=feature (a per-frame feature such as next.success) or "
        "dataset.outcome.kind=table dataset.outcome.table=outcomes.csv (episode_index, outcome)"
    )
    if (c.scorer.params or {}).get("use_outcome"):
        raise ConfigError(
            f"curation={c.name} conditions on outcomes (use_outcome=true) but the data has no outcome "
            f"labels (dataset.outcome.kind=none): {fix}, or use curation=ars_ref / ars (unconditioned)"
        )
    if c.rule == "success_only":
        raise ConfigError(
            f"curation.rule=success_only keeps successful rollouts, but the data has no labels: {fix}"
        )


def drop_unused_scorer(cfg: Any) -> None:
    """Rules that need no progress (``none``, ``success_only``) keep the privileged scorer only for the
    report's curves; on data without simulator state no scorer starts (``curation.scorer.name=none``)."""
    c = cfg.curation
    if (
        c.rule not in ("none", "success_only")
        or c.scorer.name != "privileged"
        or cfg.dataset.build.kind != "none"
    ):
        return
    feats = [info_features(e.root) for e in cfg.dataset.datasets]
    if all(f is not None and not any(k.startswith("privileged.") for k in f) for f in feats):
        c.scorer.name = "none"


def resolve_camera(cfg: Any) -> None:
    """``dataset.camera=auto``: the first camera (video feature, in the metadata's order) of the first
    dataset that has one; left as is when none has (a scorer that reads video is then refused by name)."""
    d = cfg.dataset
    if d.camera != "auto":
        return
    for e in d.datasets:
        feats = info_features(e.root) or {}
        cams = [k for k, v in feats.items() if v.get("dtype") == "video"]
        if cams:
            d.camera = cams[0]
            return
