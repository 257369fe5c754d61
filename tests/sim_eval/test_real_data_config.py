"""experiment=real_data on a dataset this project did not make: the shorthand, outcome and camera
resolution, the checks that run before the data step (features, endpoint), references from the demo
set, and the real-robot session the run ends with."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from foreign_dataset import CAMERAS, make_foreign_dataset, write_outcomes_csv
from hydra import compose, initialize_config_dir

from ars.common.config import REPO_ROOT, ConfigError, register
from sim_eval import feature_check
from sim_eval.pipeline import preflight, validate

register()


def _compose(overrides: list[str]):
    with initialize_config_dir(config_dir=str(REPO_ROOT / "configs"), version_base="1.3"):
        return compose(config_name="config", overrides=["run_dir=/tmp/unused", *overrides])


@pytest.fixture(scope="module")
def lab(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("lab")
    demos = make_foreign_dataset(root / "demos", "demos", 2, "demo", seed=1)
    rollouts = make_foreign_dataset(root / "rollouts", "rollouts", 3, "rollout", seed=2)
    csv = write_outcomes_csv(root / "outcomes.csv", {0: "success", 1: "failure", 2: "success"})
    return {"demos": demos, "rollouts": rollouts, "csv": csv, "root": root}


def _real(lab, *more: str):
    return _compose(
        [
            "experiment=real_data",
            f"dataset.demos={lab['demos']}",
            f"dataset.rollouts={lab['rollouts']}",
            "vlm=openai_compatible",
            "vlm.model=m",
            *more,
        ]
    )


def test_the_shorthand_fills_the_datasets_and_reads_camera_and_outcome_from_the_metadata(lab):
    cfg = _real(lab)
    validate(cfg)
    assert [(d.name, d.source, d.root) for d in cfg.dataset.datasets] == [
        ("demos", "demo", str(lab["demos"])),
        ("rollouts", "rollout", str(lab["rollouts"])),
    ]
    assert cfg.dataset.camera == CAMERAS[0]  # the first video feature, not the embedded scene's name
    assert cfg.dataset.outcome.kind == "none"  # no next.success recorded: unconditioned scoring
    keys = ("rule", "bins", "alpha", "horizon", "require_positive", "score_demos")
    paper = _compose(["curation=ars_ref", "experiment=stage_bins_realrobot"]).curation
    assert [cfg.curation[k] for k in keys] == [paper[k] for k in keys] == ["stage", 8, 0.3, 50, False, False]
    assert (cfg.policy.name, cfg.train.steps, dict(cfg.train.ratio)) == (
        "pi05",
        200000,
        {"demo": 1.0, "rollout": 1.0},
    )
    assert cfg.eval.kind == "real_robot" and cfg.baseline is None


def test_both_forms_or_neither_is_a_named_error(lab):
    both = _compose(
        [
            "experiment=real_data",
            f"dataset.demos={lab['demos']}",
            "+dataset.datasets=[{name: x, repo_id: a/x, root: /x, source: rollout}]",
            "vlm=sim_oracle",
        ]
    )
    with pytest.raises(ConfigError, match="either dataset.demos=ROOT or dataset.datasets"):
        validate(both)
    with pytest.raises(ConfigError, match="set dataset.demos=ROOT and/or dataset.rollouts=ROOT"):
        validate(_compose(["experiment=real_data", "vlm=sim_oracle"]))


def test_outcome_conditioning_without_labels_is_refused_and_a_table_gives_labels(lab):
    with pytest.raises(ConfigError, match="use_outcome=true.*no outcome labels"):
        validate(_real(lab, "curation=ars_outcome"))
    with pytest.raises(ConfigError, match="success_only keeps successful rollouts"):
        validate(_real(lab, "curation=success_only"))
    cfg = _real(
        lab, "dataset.outcome.kind=table", f"dataset.outcome.table={lab['csv']}", "curation=success_only"
    )
    validate(cfg)
    assert cfg.curation.scorer.name == "none"  # no simulator state: no scorer starts for a label rule


def test_vanilla_on_robot_data_starts_no_scorer(lab):
    cfg = _real(lab, "curation=vanilla")
    validate(cfg)
    assert cfg.curation.scorer.name == "none" and cfg.curation.rule == "none"


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        (["curation=privileged"], "no feature 'privileged.tcp_pos', which curation.scorer=privileged"),
        (["policy=mlp_chunk"], "no feature 'privileged.object_pos', which policy.env_state_keys"),
        (["dataset.camera=observation.images.front"], "no feature 'observation.images.front'"),
        (["policy=pi05", "policy.state_key=observation.joints"], "no feature 'observation.joints'"),
    ],
)
def test_a_feature_the_run_reads_and_the_data_lacks_is_named_before_anything_runs(lab, overrides, match):
    cfg = _real(lab, *overrides)
    validate(cfg)
    with pytest.raises(ConfigError, match=match) as e:
        feature_check.check(cfg)
    assert "it has: action, observation.images.top" in str(e.value)


def test_privileged_features_hint_at_robot_scorers_and_policies(lab):
    cfg = _real(lab, "curation=privileged")
    validate(cfg)
    with pytest.raises(ConfigError, match="curation=ars_ref") as e:
        feature_check.check(cfg)
    assert "policy=act" in str(e.value)


def test_the_act_policy_reads_every_camera(lab):
    cfg = _real(lab, "policy=act")
    validate(cfg)
    feats = feature_check.check(cfg)
    from policy.image_chunks import resolve_cameras

    assert resolve_cameras(cfg.policy.cameras, cfg.dataset.camera, feats["demos"]) == sorted(CAMERAS)


def _train(args: list[str], env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "train.py", *args],
        cwd=REPO_ROOT,
        env={**os.environ, "HYDRA_FULL_ERROR": "0", **(env or {})},
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_a_wrong_endpoint_is_reported_before_the_data_step_builds_anything(tmp_path):
    """dataset=maniskill_demo is not built under this data dir: the endpoint is checked first."""
    data = tmp_path / "data"
    t0 = time.monotonic()
    proc = _train(
        [
            "dataset=maniskill_demo",
            "curation=ars_ref",
            "vlm=openai_compatible",
            "vlm.base_url=http://127.0.0.1:9/v1",
            "vlm.model=m",
            "vlm.max_retries=0",
            f"paths.data_dir={data}",
            f"hydra.run.dir={tmp_path / 'run'}",
        ]
    )
    took = time.monotonic() - t0
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "127.0.0.1:9" in proc.stderr and "Traceback" not in proc.stderr
    assert not (data / "maniskill_demo").exists(), f"the data step ran ({took:.0f} s)"


def test_without_a_vlm_ars_stops_at_once_offering_an_endpoint_or_the_test_double(tmp_path):
    proc = _train(["curation=ars_ref", f"paths.data_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'run'}"])
    assert proc.returncode == 2
    assert "vlm=qwen36_27b_vllm" in proc.stderr and "vlm=sim_oracle" in proc.stderr
    assert "test double" in proc.stderr and "Traceback" not in proc.stderr


def test_references_from_the_demo_set(lab, tmp_path):
    from ars.agent.references import load_references
    from ars.scoring import demo_references
    from ars.scoring.run_config import open_catalog

    cfg = _real(lab)
    validate(cfg)
    catalog = open_catalog(cfg)
    keys = catalog.keys()
    path = demo_references.write(catalog, keys, tmp_path, cfg.dataset.camera)
    refs = load_references(path)
    assert [r["kind"] for r in refs] == ["image", "image"] and {r["label"] for r in refs} == {"positive"}
    assert "fasten screw 1" in refs[1]["text"]
    from PIL import Image

    assert Image.open(refs[0]["path"]).size == (64, 48)  # W x H of the dataset's own camera
    assert demo_references.write(catalog, keys, tmp_path, cfg.dataset.camera) == path  # reused
    rollouts_only = [k for k in keys if catalog.source_of(k) == "rollout"]
    with pytest.raises(ConfigError, match="add dataset.demos=ROOT"):
        demo_references.write(catalog, rollouts_only, tmp_path, cfg.dataset.camera)


def _fake_run(root: Path, step: int) -> Path:
    ckpt = root / "train" / "checkpoints" / f"{step:06d}" / "pretrained_model"
    ckpt.mkdir(parents=True)
    (ckpt / "config.json").write_text("{}")
    return root


def test_the_run_ends_by_writing_the_session_and_the_plan_against_a_baseline(lab, tmp_path):
    from real_robot.store import TrialStore
    from sim_eval import stage_evaluate

    db = tmp_path / "cell.db"
    base = _fake_run(tmp_path / "bc_run", 300)
    run = _fake_run(tmp_path / "ars_run", 200)
    cfg = _real(
        lab, f"eval.real_robot.db={db}", f"eval.real_robot.baseline={base}", "eval.real_robot.trials=20"
    )
    validate(cfg)
    r = stage_evaluate.run(cfg, run)
    assert (r["session"], r["baseline_session"], r["plan"]) == (
        "ars_ref_seed0",
        "baseline_bc_run",
        "ars_ref_seed0_vs_baseline_bc_run",
    )
    assert r["next"] == f"python -m real_robot session resume db={db} plan=ars_ref_seed0_vs_baseline_bc_run"
    store = TrialStore.open(str(db))
    s = store.session("ars_ref_seed0").spec
    assert (s.checkpoint_step, s.planned_trials, s.checkpoint) == (
        200,
        20,
        str(run / "train" / "checkpoints" / "000200" / "pretrained_model"),
    )
    assert store.session("baseline_bc_run").spec.checkpoint_step == 300
    assert json.loads((run / "evaluate" / "real_robot.json").read_text())["plan"] == r["plan"]
    again = stage_evaluate.run(cfg, run)
    assert again["created"] is False  # the same values: reused, not duplicated
    by_name = _real(
        lab,
        f"eval.real_robot.db={db}",
        "eval.real_robot.baseline=baseline_bc_run",
        "eval.real_robot.session=ars_b",
        "eval.real_robot.trials=20",
    )
    assert stage_evaluate.run(by_name, run)["baseline_session"] == "baseline_bc_run"
    bad = _real(
        lab, f"eval.real_robot.db={db}", "eval.real_robot.baseline=nobody", "eval.real_robot.trials=20"
    )
    with pytest.raises(ConfigError, match="no session of that name.*known: ars_b, ars_ref_seed0"):
        stage_evaluate.run(bad, run)


def test_a_simulator_baseline_is_refused_with_the_robot_evaluation(lab):
    with pytest.raises(ConfigError, match="set baseline=null"):
        validate(_real(lab, "baseline=vanilla"))


def test_preflight_checks_features_of_data_the_step_will_build(tmp_path):
    """The embedded benchmark data is not generated here: its generator's declared features are used."""
    cfg = _compose(["curation=privileged", "policy=act", f"paths.data_dir={tmp_path}"])
    validate(cfg)
    with pytest.raises(ConfigError, match="policy=act reads camera images.*has no camera"):
        preflight(cfg)
