"""A tiny demo-data build (1 demo + 2 rollouts at 64 px) into tmp_path: datasets, sidecar, resume."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sim_eval.datagen.demo_data import build_demo_data, cache_path
from sim_eval.datagen.lerobot_writer import SIDECAR_COLUMNS, read_sidecar
from sim_eval.maniskill import rollout, scene
from sim_eval.maniskill.episode_record import load_record
from sim_eval.maniskill.features import lerobot_features

# ManiSkill 3.0.1 calls np.isnan on torch tensors each step (a NumPy 2 deprecation, harmless here).
pytestmark = [pytest.mark.sim, pytest.mark.filterwarnings("ignore:__array_wrap__:DeprecationWarning")]

BUILD = dict(n_demos=1, n_rollouts=2, seed=0, image_size=64, progress=False)
REPO_IDS = {"demo": "ars_learn/maniskill_demos", "rollout": "ars_learn/maniskill_rollouts"}
COUNTS = {"demo": 1, "rollout": 2}


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> tuple[Path, dict[str, Path]]:
    out = tmp_path_factory.mktemp("demo_build")
    return out, build_demo_data(out, **BUILD)


def _forbid_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(*args, **kwargs):
        raise AssertionError("the simulator was used")

    monkeypatch.setattr(scene, "make_env", boom)
    monkeypatch.setattr(rollout, "simulate_episode", boom)


@pytest.mark.parametrize("source", ["demo", "rollout"])
def test_build_writes_lerobot_datasets_with_the_contract(built, source: str) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    out, paths = built
    assert paths[source] == out / ("maniskill_demos" if source == "demo" else "maniskill_rollouts")
    ds = LeRobotDataset(REPO_IDS[source], root=paths[source], video_backend="pyav")
    expected = lerobot_features(64)
    for key, spec in expected.items():
        assert ds.features[key]["dtype"] == spec["dtype"]
        assert tuple(ds.features[key]["shape"]) == tuple(spec["shape"])
    assert ds.features["observation.images.main"]["names"] == ["height", "width", "channels"]
    assert ds.fps == 10 and ds.meta.total_episodes == COUNTS[source]

    records = [load_record(cache_path(out, source, i)) for i in range(COUNTS[source])]
    assert ds.meta.total_frames == sum(r.num_frames for r in records)
    table = read_sidecar(paths[source])
    assert tuple(table.columns) == SIDECAR_COLUMNS
    assert table["episode_index"].tolist() == list(range(COUNTS[source]))
    assert set(table["source"]) == {source}
    for row, record in zip(table.itertuples(), records, strict=True):
        assert row.outcome == ("success" if record.final_success else "failure")
        assert row.instruction == record.meta.instruction and row.seed == record.meta.seed
        assert row.instruction.startswith("pick up the ") and row.target_object in row.instruction
        assert (row.faults == "") == (source == "demo")

    last = records[0].num_frames - 1
    item = ds[last]
    assert item["observation.images.main"].shape == (3, 64, 64)
    assert int(item["frame_index"]) == last and item["task"] == records[0].meta.instruction
    np.testing.assert_allclose(
        item["observation.state"].numpy(), records[0].arrays["observation.state"][last]
    )
    assert bool(item["next.success"]) == records[0].final_success


def test_rerun_with_a_matching_manifest_is_a_no_op(built, monkeypatch: pytest.MonkeyPatch) -> None:
    out, paths = built
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["params"]["n_rollouts"] == 2 and manifest["summary"]["demo"]["episodes"] == 1
    stamp = {p: p.stat().st_mtime_ns for p in paths["rollout"].rglob("*") if p.is_file()}
    _forbid_simulation(monkeypatch)
    assert build_demo_data(out, **BUILD) == paths
    assert {p: p.stat().st_mtime_ns for p in paths["rollout"].rglob("*") if p.is_file()} == stamp


def test_without_manifest_the_cache_rebuilds_the_datasets(built, monkeypatch: pytest.MonkeyPatch) -> None:
    out, paths = built
    (out / "manifest.json").unlink()
    with monkeypatch.context() as patch:
        _forbid_simulation(patch)
        build_demo_data(out, **BUILD)
    assert (out / "manifest.json").exists()
    assert read_sidecar(paths["rollout"])["episode_index"].tolist() == [0, 1]

    # A lost cache file is simulated again, alone, and comes out identical.
    before = load_record(cache_path(out, "rollout", 1))
    cache_path(out, "rollout", 1).unlink()
    (out / "manifest.json").unlink()
    calls: list[tuple[str, int]] = []
    real = rollout.simulate_episode

    def counting(env, source, ep_seed, *args, **kwargs):
        calls.append((source, ep_seed))
        return real(env, source, ep_seed, *args, **kwargs)

    monkeypatch.setattr(rollout, "simulate_episode", counting)
    build_demo_data(out, **BUILD)
    assert calls == [("rollout", rollout.episode_seed(0, "rollout", 1))]
    after = load_record(cache_path(out, "rollout", 1))
    assert after.meta == before.meta
    for key, value in before.arrays.items():
        np.testing.assert_array_equal(after.arrays[key], value, err_msg=key)
