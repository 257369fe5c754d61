"""policy=act on data this project did not make: two non-square cameras, 15 fps, 7-D state and action, no
simulator features. Trains through the real loop, reloads with LeRobot's own ACTPolicy, and refuses a camera
the dataset does not have, naming the ones it has."""

import json

import numpy as np
import pandas as pd
import pytest
from foreign_dataset import CAMERAS, HEIGHT, WIDTH, make_foreign_dataset, write_outcomes_csv

from policy.build import PolicyConfigError, build_policy, camera_args
from policy.chunk_pools import ChunkPools
from policy.image_chunks import ImageChunks, cameras_for, dataset_features
from policy.trainer import TrainSettings, train

H = 4
WRIST, TOP = CAMERAS
TINY = {"dim_model": 32, "n_heads": 2, "dim_feedforward": 64, "n_encoder_layers": 1, "latent_dim": 8}


@pytest.fixture(scope="module")
def foreign(tmp_path_factory):
    root = tmp_path_factory.mktemp("foreign")
    demos = make_foreign_dataset(root / "demos", "demos", 2, "demo", seed=0)
    rollouts = make_foreign_dataset(root / "rollouts", "rollouts", 2, "rollout", seed=1)
    write_outcomes_csv(rollouts / "outcomes.csv", {0: "success", 1: "failure"})
    return {"demos": demos, "rollouts": rollouts}


def _specs(foreign):
    return [("demos", "lab/demos", foreign["demos"]), ("rollouts", "lab/rollouts", foreign["rollouts"])]


def _selection(chunks: ImageChunks) -> pd.DataFrame:
    """Every chunk start of every episode kept, demos then rollouts (global episode indices in that order)."""
    rows, offset = [], 0
    for name, source in (("demos", "demo"), ("rollouts", "rollout")):
        eps = chunks.datasets[name].meta.episodes
        for local in range(len(eps)):
            rows += [(offset + local, t, True, source, name, local) for t in range(int(eps[local]["length"]))]
        offset += len(eps)
    cols = ["episode_index", "frame_index", "kept", "source", "dataset", "dataset_episode_index"]
    return pd.DataFrame(rows, columns=cols)


@pytest.fixture(scope="module")
def chunks(foreign):
    specs = _specs(foreign)
    return ImageChunks(
        specs, H, cameras_for("all", "observation.images.main", dataset_features(specs)), "observation.state"
    )


@pytest.fixture(scope="module")
def trained(chunks, tmp_path_factory):
    import torch

    out = tmp_path_factory.mktemp("act_train")
    torch.manual_seed(0)
    built = build_policy(
        "act", H, chunks.dims(), chunks.stats(), {**camera_args("act", chunks.cameras), **TINY}
    )
    pools = ChunkPools.from_selection(_selection(chunks))
    summary = train(
        out, built, pools, chunks, TrainSettings(steps=3, batch_size=4, save_every=3, progress=False)
    )
    return out, summary


def test_the_foreign_data_reads_with_the_projects_reader(foreign):
    from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec

    specs = [DatasetSpec("demos", "lab/demos", foreign["demos"], "demo")]
    specs.append(DatasetSpec("rollouts", "lab/rollouts", foreign["rollouts"], "rollout"))
    catalog = EpisodeCatalog(specs, TOP, OutcomeSpec(kind="table", table="outcomes.csv"))
    keys = catalog.keys()
    assert len(keys) == 4
    trajs = [catalog.open(k) for k in keys]
    assert [t.instruction for t in trajs] == ["fasten screw 1", "fasten screw 2"] * 2
    assert [t.outcome for t in trajs] == [None, None, True, False]
    assert all(t.fps == 15 and t.size == (HEIGHT, WIDTH) and 12 <= t.n_frames <= 20 for t in trajs)
    frames = trajs[2].frames_at(np.array([0, trajs[2].last_frame]))
    assert frames.shape == (2, HEIGHT, WIDTH, 3) and frames.std() > 10  # not a solid colour
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).max() > 100  # the square moved
    catalog.close()


def test_all_resolves_to_every_camera_with_its_shape(chunks):
    assert chunks.cameras == sorted(CAMERAS)
    s = chunks.sample(_selection(chunks).pipe(ChunkPools.from_selection).chunk("rollout", 0))
    for cam in CAMERAS:
        assert s[cam].shape == (3, HEIGHT, WIDTH) and s[cam].dtype == np.float32
        assert 0.0 <= s[cam].min() and s[cam].max() <= 1.0
    assert s["observation.state"].shape == (7,) and s["action"].shape == (H, 7)
    assert s["action_is_pad"].shape == (H,) and s["task"] == "fasten screw 1"
    assert chunks.dims() == {
        TOP: (3, HEIGHT, WIDTH),
        WRIST: (3, HEIGHT, WIDTH),
        "observation.state": (7,),
        "action": (7,),
    }
    assert set(chunks.stats()) == {*CAMERAS, "observation.state", "action"}


def test_three_steps_then_lerobot_reloads_the_checkpoint(trained, chunks):
    import torch
    from lerobot.policies.act.modeling_act import ACTPolicy

    out, summary = trained
    assert summary["steps"] == 3 and np.isfinite(summary["final_loss"])
    assert summary["samples_drawn_this_run"]["demo"] + summary["samples_drawn_this_run"]["rollout"] == 12
    pm = out / "checkpoints" / "000003" / "pretrained_model"
    policy = ACTPolicy.from_pretrained(pm)
    feats = policy.config.input_features
    assert {k: tuple(v.shape) for k, v in feats.items() if k in CAMERAS} == {
        c: (3, HEIGHT, WIDTH) for c in CAMERAS
    }
    assert policy.config.chunk_size == H and policy.config.n_action_steps <= H
    assert json.loads((pm / "config.json").read_text())["type"] == "act"
    built = build_policy("act", H, chunks.dims(), chunks.stats(), {"cameras": chunks.cameras, **TINY})
    s = chunks.sample(ChunkPools.from_selection(_selection(chunks)).chunk("demo", 0))
    batch = built.preprocessor({k: torch.as_tensor(s[k])[None] for k in (*CAMERAS, "observation.state")})
    policy.eval()
    assert policy.select_action(batch).shape == (1, 7)


def test_a_one_camera_list_trains(foreign, tmp_path):
    specs = _specs(foreign)
    cams = cameras_for([WRIST], "observation.images.main", dataset_features(specs))
    one = ImageChunks(specs, H, cams, "observation.state")
    assert one.cameras == [WRIST] and set(
        one.sample(ChunkPools.from_selection(_selection(one)).chunk("demo", 1))
    ) == {
        WRIST,
        "observation.state",
        "action",
        "action_is_pad",
        "task",
    }
    built = build_policy("act", H, one.dims(), one.stats(), {**camera_args("act", one.cameras), **TINY})
    assert list(built.policy.config.image_features) == [WRIST]
    summary = train(
        tmp_path,
        built,
        ChunkPools.from_selection(_selection(one)),
        one,
        TrainSettings(1, 2, 1, progress=False),
    )
    assert summary["steps"] == 1


def test_an_unknown_camera_names_the_datasets_cameras(foreign):
    with pytest.raises(
        PolicyConfigError,
        match=r"'observation.images.main' not found in dataset demos; its cameras: "
        r"observation.images.top, observation.images.wrist",
    ):
        ImageChunks(_specs(foreign), H, cameras_for(None, "observation.images.main", {}), "observation.state")
    with pytest.raises(PolicyConfigError, match="camera 'observation.images.front' not found"):
        ImageChunks(_specs(foreign), H, ["observation.images.front", TOP], "observation.state")
    with pytest.raises(PolicyConfigError, match="'observation.state' is not a camera"):
        ImageChunks(_specs(foreign), H, ["observation.state"], "observation.state")


def test_camera_arguments_follow_the_builder():
    assert camera_args("act", [WRIST, TOP]) == {"cameras": [WRIST, TOP]}
    assert camera_args("pi05", [TOP]) == {"camera": TOP}  # pi05 keeps its single camera argument
    with pytest.raises(PolicyConfigError, match="pi05 reads one camera"):
        camera_args("pi05", [WRIST, TOP])


def _config(foreign, tmp_path, overrides):
    from factories import compose_config, datasets_override
    from omegaconf import OmegaConf

    cfg = compose_config(
        [
            "dataset=lerobot",
            datasets_override(foreign["demos"], foreign["rollouts"], "lab/demos", "lab/rollouts"),
            "dataset.outcome.kind=none",
            "policy=act",
            "stages=[train]",
            f"curate.from_run={tmp_path / 'from'}",
            f"curation.horizon={H}",
            f"paths.data_dir={tmp_path}",
            f"run_dir={tmp_path / 'run'}",
            "progress_bars=false",
            "train.steps=2",
            "train.batch_size=2",
            "train.save_every=2",
            *[f"policy.params.{k}={v}" for k, v in TINY.items()],
            *overrides,
        ]
    )
    OmegaConf.set_struct(cfg, False)
    return cfg


def test_the_train_stage_reads_every_camera_of_policy_act(foreign, chunks, tmp_path):
    """``policy=act`` as train.py runs it: ``cameras: all`` resolved from the data, LeRobot's checkpoint."""
    from lerobot.policies.act.configuration_act import ACTConfig

    from policy import stage_train
    from sim_eval.pipeline import validate

    cfg = _config(foreign, tmp_path, [])
    validate(cfg)
    (tmp_path / "from" / "curate").mkdir(parents=True)
    _selection(chunks).to_parquet(tmp_path / "from" / "curate" / "selection.parquet")
    result = stage_train.run(cfg, tmp_path / "run")
    assert result["steps"] == 2 and result["policy"] == "act"
    pm = tmp_path / "run" / "train" / "checkpoints" / "000002" / "pretrained_model"
    assert set(ACTConfig.from_pretrained(pm).image_features) == set(CAMERAS)


@pytest.mark.parametrize("cameras", ["[]", "[a,a]", "{a: 1}"])
def test_a_malformed_camera_setting_is_a_config_error(foreign, tmp_path, cameras):
    from ars.common.config import ConfigError
    from sim_eval.pipeline import validate

    with pytest.raises(ConfigError, match="policy.cameras"):
        validate(_config(foreign, tmp_path, [f"policy.cameras={cameras}"]))
