"""The Hydra config tree: every preset composes and validates; bad options fail naming the key."""

import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from ars.common.config import REPO_ROOT, ConfigError, register
from sim_eval.pipeline import validate

CONFIGS = REPO_ROOT / "configs"
register()


def _compose(overrides):
    with initialize_config_dir(config_dir=str(CONFIGS), version_base="1.3"):
        return compose(config_name="config", overrides=overrides)


def _names(group):
    return sorted(p.stem for p in (CONFIGS / group).glob("*.yaml"))


# what a preset's scorer needs before it can be built (an endpoint, an input file)
NEEDS = {"gvl": ["vlm=qwen36_27b_vllm"], "topreward": ["vlm=qwen36_27b_vllm", "vlm.thinking=false"]}


@pytest.mark.parametrize("name", _names("curation"))
def test_every_curation_preset_composes(name, tmp_path):
    extra = ["vlm=sim_oracle"] if name.startswith("ars") else NEEDS.get(name, [])
    if name == "external":
        (tmp_path / "pred.csv").write_text("episode_index,frame_index,progress\n0,0,0.0\n")
        extra = [f"curation.scorer.params.file={tmp_path / 'pred.csv'}"]
    if name in ("distilled", "cascade"):  # a saved progress model (tiny, random: only its folder matters)
        from factories import save_tiny_model

        save_tiny_model(tmp_path / "model")
        extra = [f"curation.scorer.params.model={tmp_path / 'model'}", "vlm=sim_oracle"]
    cfg = _compose([f"curation={name}", *extra])
    validate(cfg)
    assert cfg.curation.name == name


def test_ars_without_a_vlm_says_how_to_choose_one():
    with pytest.raises(ConfigError, match="vlm=qwen36_27b_vllm .*vlm=sim_oracle"):
        validate(_compose(["curation=ars"]))


@pytest.mark.parametrize("name", _names("vlm"))
def test_every_vlm_config_composes_with_ars(name, monkeypatch):
    monkeypatch.setenv("ARS_VLM_MODEL", "some-model")
    cfg = _compose(["curation=ars", f"vlm={name}"])
    validate(cfg)
    assert cfg.vlm.name == name


@pytest.mark.parametrize("name", _names("experiment"))
def test_every_experiment_composes(name):
    needs = {"real_data": ["dataset.demos=/lab/demos", "dataset.rollouts=/lab/rollouts", "vlm=sim_oracle"]}
    cfg = _compose([f"experiment={name}", *needs.get(name, [])])
    validate(cfg)
    assert cfg.curation.rule in ("zero", "stage")


def test_experiment_overlays_the_curation_preset():
    cfg = _compose(["curation=privileged", "experiment=stage_bins_realrobot"])
    assert (cfg.curation.rule, cfg.curation.bins, cfg.curation.alpha, cfg.curation.horizon) == (
        "stage",
        8,
        0.3,
        50,
    )


@pytest.mark.parametrize(
    ("preset", "rule"), [("vanilla", "none"), ("success_only", "success_only"), ("privileged", "zero")]
)
def test_libero_protocol_keeps_each_presets_selection_rule(preset, rule):
    """tab:libero rows: the experiment sets H, the budget and LIBERO evaluation, never the rule."""
    cfg = _compose(["experiment=libero_long_bc", f"curation={preset}"])
    validate(cfg)
    assert (cfg.curation.name, cfg.curation.rule, cfg.curation.horizon) == (preset, rule, 10)
    assert (cfg.train.steps, cfg.train.save_every, dict(cfg.train.ratio)) == (
        30000,
        2000,
        {"demo": 0.0, "rollout": 1.0},
    )
    assert (cfg.eval.kind, cfg.eval.libero.every, cfg.eval.libero.rollouts) == ("libero", 2000, 100)
    assert list(cfg.stages) == ["curate", "train", "evaluate"]


def test_default_is_the_embedded_maniskill_data_with_privileged_zero_threshold():
    cfg = _compose([])
    assert cfg.dataset.name == "maniskill_mix" and cfg.dataset.build.kind == "maniskill_benchmark"
    assert cfg.curation.scorer.name == "privileged" and cfg.curation.rule == "zero"
    assert list(cfg.stages) == ["curate", "train", "evaluate"]
    assert cfg.policy.name == "mlp_chunk" and cfg.train.steps >= 1 and cfg.baseline == "vanilla"


def test_preset_keys_are_overridable():
    cfg = _compose(["curation=privileged", "curation.rule=stage", "curation.bins=8", "curation.alpha=0.3"])
    validate(cfg)
    assert (cfg.curation.rule, cfg.curation.bins, cfg.curation.alpha) == ("stage", 8, 0.3)


def test_lerobot_dataset_config_needs_a_root():
    cfg = _compose(["dataset=lerobot", "dataset.datasets.0.root=/data/x"])
    validate(cfg)
    assert cfg.dataset.datasets[0].root == "/data/x"


@pytest.mark.parametrize(
    "overrides, match",
    [
        (
            ["curation.rule=best"],
            r"curation.rule='best' is not valid; choose one of: none, success_only, zero",
        ),
        (["curation.alpha=2"], r"curation: alpha must lie in \(0, 1\]"),
        (["curation.horizon=0"], "horizon must be an integer >= 1"),
        (
            ["curation.scorer.name=gpt"],
            r"curation.scorer.name='gpt' is not valid; choose one of: none, ars, .*privileged",
        ),
        (["stages=[curate,plot]"], r"stages='plot' is not valid; choose one of: curate, train, evaluate"),
        (["stages=[train]"], "stages without curate need curate.from_run"),
        (["stages=[evaluate]"], "stages without train need eval.from_run"),
        (["policy.name=pi7"], r"policy.name='pi7' is not valid; choose one of: act, act_small"),
        (["train.steps=0"], "train.steps must be >= 1"),
        (["train.ratio.demo=-1"], "train.ratio.demo must be >= 0"),
        (["eval.checkpoints=best"], "eval.checkpoints='best'"),
        (["dataset.outcome.kind=label"], "dataset.outcome.kind='label'"),
        (["dataset.datasets.0.source=demos"], r"dataset.datasets\[0\].source='demos'"),
        (["dataset.datasets.0.name=a/b"], r"dataset.datasets\[0\].name='a/b'"),
        (
            ["dataset=lerobot"],
            r"missing value for dataset.datasets\[0\].root .*dataset.datasets.0.root=\.\.\.",
        ),
        (["+curation.scorer.params.foo=1"], r"unknown parameter\(s\) \['foo'\]; accepted: success_feature"),
        (["+curation.scorer.params.near=0.5"], r"need 0 < near < far"),
        (["curation.executor=slurm"], r"curation.executor='slurm' is not valid; choose one of: local, ray"),
        (["curation.executor=ray", "ray.scoring.actors=0"], r"ray.scoring.actors must be >= 1"),
        (["curation.min_completion=1.5"], r"curation.min_completion must be in \[0, 1\]"),
        (["curation.max_infra_runs=0"], r"curation.max_infra_runs must be >= 1"),
        (["curation.endpoint_check=full"], r"curation.endpoint_check='full' is not valid; choose one of"),
        (["stages=[curate,train,evaluate]", "eval.executor=slurm"], r"eval.executor='slurm' is not valid"),
        (
            ["stages=[curate,train,evaluate]", "eval.executor=ray", "ray.eval.num_cpus=-1"],
            r"ray.eval.num_cpus",
        ),
        (["stages=[curate,train,evaluate]", "eval.block=0"], r"eval.block must be >= 1, got 0"),
        (
            ["stages=[curate,train,evaluate]", "eval.kind=libero", "eval.executor=ray", "ray.eval.actors=0"],
            r"ray.eval.actors must be >= 1",
        ),
        (["stages=[curate,train,evaluate]", "eval.kind=libero", "eval.libero.block=0"], r"eval.libero.block"),
    ],
)
def test_bad_values_name_the_key(overrides, match):
    with pytest.raises(ConfigError, match=match):
        validate(_compose(overrides))


def _train(*args, cwd=REPO_ROOT):
    return subprocess.run(
        [sys.executable, str(Path(REPO_ROOT) / "train.py"), *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.mark.parametrize("group", ["local", "cluster"])
def test_ray_configs_compose_and_validate(group):
    cfg = _compose([f"ray={group}", "curation.executor=ray"])
    validate(cfg)
    assert cfg.ray.address == (None if group == "local" else "auto") and cfg.ray.scoring.num_gpus == 0


def test_unknown_option_lists_the_choices():
    proc = _train("curation=nope")
    assert proc.returncode != 0
    assert "Could not find 'curation/nope'" in proc.stderr
    assert "privileged" in proc.stderr and "vanilla" in proc.stderr


def test_wrongly_typed_value_names_the_key():
    proc = _train("curation.bins=many")
    assert proc.returncode != 0
    assert "curation.bins" in proc.stderr and "many" in proc.stderr


def test_unknown_key_is_refused():
    proc = _train("curation.bnis=4")
    assert proc.returncode != 0
    assert "bnis" in proc.stderr


def test_unknown_experiment_lists_the_choices():
    proc = _train("experiment=nope")
    assert proc.returncode != 0
    assert "Could not find 'experiment/nope'" in proc.stderr and "stage_bins_realrobot" in proc.stderr


@pytest.mark.parametrize("launcher", ["local", "slurm"])
def test_launcher_configs_compose(launcher):
    with initialize_config_dir(config_dir=str(CONFIGS), version_base="1.3"):
        cfg = compose(
            config_name="config", overrides=[f"hydra/launcher={launcher}"], return_hydra_config=True
        )
    target = cfg.hydra.launcher._target_
    assert ("Joblib" in target) if launcher == "local" else ("Slurm" in target)


def test_random_keep_preset_composes_and_validates():
    from ars.common.config import compose as ars_compose

    cfg = ars_compose(["curation=random_keep"])
    validate(cfg)
    c = cfg.curation
    assert (c.name, c.scorer.name, dict(c.scorer.params), c.rule) == (
        "random_keep",
        "privileged",
        {},
        "random_keep",
    )
    assert (c.random_ratio, c.random_seed, c.horizon, c.score_demos) == ("zero", None, 10, False)
    # its ratio is the zero rule's on the curves of curation=privileged: same scorer, horizon and candidates
    p = ars_compose(["curation=privileged"]).curation
    assert (p.rule, p.scorer.name, p.horizon, p.include_tail) == (
        "zero",
        c.scorer.name,
        c.horizon,
        c.include_tail,
    )
    cfg = ars_compose(["curation=random_keep", "curation.random_ratio=0.5", "curation.random_seed=7"])
    validate(cfg)
    assert (cfg.curation.random_ratio, cfg.curation.random_seed) == (0.5, 7)
    assert ars_compose(["curation=random_keep", "curation.random_ratio=1"]).curation.random_ratio == 1


@pytest.mark.slow
def test_random_keep_curate_summary_records_the_ratio_and_the_run_seed(tiny_data, tmp_path):
    import json

    from factories import curate_on_fixture

    _, zero = curate_on_fixture(tiny_data, tmp_path, ["curation=privileged"])
    _, rand = curate_on_fixture(tiny_data, tmp_path, ["curation=random_keep", "seed=3"])
    assert (rand["rule"], rand["random_ratio_source"], rand["random_seed"]) == ("random_keep", "zero", 3)
    assert (
        rand["rollout_kept"] == zero["rollout_kept"]
        and rand["rollout_candidates"] == zero["rollout_candidates"]
    )
    assert rand["random_ratio"] == rand["retained_ratio"] == zero["retained_ratio"]
    assert json.loads((tmp_path / "run" / "curate" / "summary.json").read_text())["random_seed"] == 3
    _, fixed = curate_on_fixture(
        tiny_data, tmp_path, ["curation=random_keep", "curation.random_ratio=0.5", "curation.random_seed=9"]
    )
    assert (fixed["random_ratio_source"], fixed["random_ratio"], fixed["random_seed"]) == ("fixed", 0.5, 9)


@pytest.mark.parametrize(
    "preset, rule, ratio",
    [
        ("vanilla", "none", {"demo": 0.0, "rollout": 1.0}),
        ("success_only", "success_only", {"demo": 0.0, "rollout": 1.0}),
        ("privileged", "zero", {"demo": 0.0, "rollout": 1.0}),
        ("privileged_stage", "stage", {"demo": 0.0, "rollout": 1.0}),
        ("random_keep", "random_keep", {"demo": 0.0, "rollout": 1.0}),
        ("expert_only", "none", {"demo": 1.0, "rollout": 0.0}),
    ],
)
def test_curation_benchmark_rows(preset, rule, ratio):
    """The benchmark's rows share data, policy, budget and test bank; the preset sets the rule and, for
    expert_only alone, the pools."""
    cfg = _compose(["experiment=maniskill_curation", f"curation={preset}"])
    validate(cfg)
    assert cfg.curation.rule == rule and cfg.dataset.name == "maniskill_benchmark"
    assert dict(cfg.curation.get("train_ratio") or cfg.train.ratio) == ratio
    assert cfg.policy.name == "mlp_chunk" and cfg.baseline is None
    assert cfg.eval.bank.endswith("banks/test.json") and cfg.train.steps // cfg.train.save_every <= 3
