"""The curate stage only reads its dataset: data the project generates is built before it (train.py's data
step), and a missing build stops with the command that makes it."""

import json

import pytest
from factories import compose_config
from omegaconf import OmegaConf

from ars.scoring import run_config, stage_curate


def _cfg(tmp_path, *overrides):
    cfg = compose_config([f"paths.data_dir={tmp_path / 'data'}", f"run_dir={tmp_path / 'run'}", *overrides])
    OmegaConf.set_struct(cfg, False)
    return cfg


def test_curate_stage_does_not_build_the_demo_data_and_names_the_command(tmp_path):
    cfg = _cfg(tmp_path, "dataset=maniskill_demo", "stages=[curate]")
    with pytest.raises(FileNotFoundError) as e:
        stage_curate.run(cfg, tmp_path / "run")
    msg = str(e.value)
    assert "no maniskill_demo data" in msg and "python -m sim_eval.datagen.demo_data" in msg
    assert f"out={tmp_path / 'data' / 'maniskill_demo'}" in msg and "demos=20 rollouts=40" in msg
    assert not (tmp_path / "data").exists(), "the curate stage must not generate data"


def test_missing_benchmark_data_names_its_generator(tmp_path):
    cfg = _cfg(tmp_path, "dataset=maniskill_mix")
    with pytest.raises(FileNotFoundError, match=r"sim_eval\.datagen\.benchmark_data .*rollouts=200"):
        run_config.require_built(cfg)


def test_built_data_and_own_data_pass_the_check(tmp_path):
    cfg = _cfg(tmp_path, "dataset=maniskill_mix")
    out = tmp_path / "data" / "maniskill_mix"
    out.mkdir(parents=True)
    (out / "manifest.json").write_text(json.dumps({"params": {}}))
    run_config.require_built(cfg)
    run_config.require_built(_cfg(tmp_path, "dataset=lerobot", "dataset.datasets.0.root=/nowhere"))


def test_the_data_step_checks_benchmark_data_and_skips_own_data(tmp_path):
    from sim_eval.datagen import dataset_build

    with pytest.raises(FileNotFoundError, match="benchmark_data"):
        dataset_build.build(_cfg(tmp_path, "dataset=maniskill_mix"))
    assert dataset_build.build(_cfg(tmp_path, "dataset=lerobot", "dataset.datasets.0.root=/x")) is None


def test_a_methods_train_ratio_is_checked_with_the_train_stage(tmp_path):
    from ars.common.config import ConfigError
    from policy import run_config as train_config

    cfg = _cfg(tmp_path)
    cfg.curation.train_ratio = {"demo": 1.0, "expert": 0.0}
    run_config.validate(cfg)  # a curation-only run does not train: nothing to check
    with pytest.raises(ConfigError, match="curation.train_ratio key='expert'"):
        train_config.validate(cfg)


def test_demo_data_built_with_other_settings_is_refused(tmp_path):
    cfg = _cfg(tmp_path, "dataset=maniskill_demo")
    out = tmp_path / "data" / "maniskill_demo"
    out.mkdir(parents=True)
    params = {"generator_version": 1, "n_demos": 20, "n_rollouts": 40, "seed": 0, "image_size": 128}
    (out / "manifest.json").write_text(json.dumps({"params": params}))
    run_config.require_built(cfg)
    with pytest.raises(FileNotFoundError, match=r"other settings.*rollouts=80"):
        run_config.require_built(_cfg(tmp_path, "dataset=maniskill_demo", "dataset.build.n_rollouts=80"))
