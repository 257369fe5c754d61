"""The training loop's batch assembly at once (issue 29) equals the one-draw-at-a-time path it replaced:
the same draws in the same order across RNG blocks and ranks, the same chunk values, pads and tasks."""

import numpy as np
import pandas as pd
import pytest

from policy.chunk_pools import ChunkPools
from policy.sampler import _BLOCK, SamplerError, StratifiedSampler
from policy.state_chunks import Columns, StateChunks
from policy.trainer import _next_batch, collate


def _columns(rng: np.random.Generator, lengths: list[int], task: str) -> Columns:
    n = sum(lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    return Columns(
        rng.normal(size=(n, 3)).astype(np.float32),
        rng.normal(size=(n, 4)).astype(np.float32),
        rng.normal(size=(n, 2)).astype(np.float32),
        starts,
        np.asarray(lengths, dtype=np.int64),
        [f"{task} {e}" for e in range(len(lengths))],
    )


def _setup():
    rng = np.random.default_rng(0)
    columns = {"r": _columns(rng, [7, 12, 3], "roll"), "d": _columns(rng, [9, 5], "demo")}
    rows = []
    for name, source, eps in (("r", "rollout", [7, 12, 3]), ("d", "demo", [9, 5])):
        for e, n in enumerate(eps):
            for t in range(n):
                g = e if name == "r" else 3 + e
                rows.append((g, t, bool(rng.random() < 0.7), source, name, e))
    sel = pd.DataFrame(
        rows, columns=["episode_index", "frame_index", "kept", "source", "dataset", "dataset_episode_index"]
    )
    return ChunkPools.from_selection(sel), StateChunks(columns, horizon=5)


@pytest.mark.parametrize("rank,world", [(0, 1), (1, 3)])
def test_take_arrays_is_the_iterator_stream_across_blocks(rank, world):
    a = StratifiedSampler(
        {"demo": 11, "rollout": 30}, {"demo": 1, "rollout": 2}, seed=4, rank=rank, world_size=world
    )
    b = StratifiedSampler(
        {"demo": 11, "rollout": 30}, {"demo": 1, "rollout": 2}, seed=4, rank=rank, world_size=world
    )
    for n in (5, _BLOCK - 3, 2 * _BLOCK + 1, 0, 7):  # batches that straddle RNG blocks
        pool, index = a.take_arrays(n)
        assert [(a.pools[p], int(i)) for p, i in zip(pool, index, strict=True)] == b.take(n)
        assert a.position == b.position
    with pytest.raises(SamplerError, match="-1"):
        a.take_arrays(-1)


def test_batch_equals_the_per_sample_collate_and_counts_draws():
    pools, chunks = _setup()
    fast = StratifiedSampler(pools.sizes(), {"demo": 1, "rollout": 1}, seed=2)
    slow = StratifiedSampler(pools.sizes(), {"demo": 1, "rollout": 1}, seed=2)
    drawn = dict.fromkeys(pools.sizes(), 0)
    for _ in range(3):
        got = _next_batch(fast, pools, chunks, 64, drawn)
        want = collate([chunks.sample(pools.chunk(p, i)) for p, i in slow.take(64)])
        assert list(got) == list(want)
        assert got["task"] == want["task"]
        for key in want:
            if key != "task":
                assert got[key].dtype == want[key].dtype and got[key].shape == want[key].shape
                assert bool((got[key] == want[key]).all()), key
    assert sum(drawn.values()) == 192 and min(drawn.values()) > 0
    assert bool(got["action_is_pad"].any())  # chunks near an episode's end are padded, as before


def test_gather_refuses_an_index_outside_its_pool():
    pools, _ = _setup()
    with pytest.raises(IndexError, match="outside pool 'demo'"):
        pools.gather(["demo", "rollout"], np.array([0]), np.array([10_000]))


def test_columns_read_through_arrow_equal_the_numpy_format(tiny_data):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from policy.state_chunks import column_array

    ds = LeRobotDataset("test/rollouts", root=tiny_data["rollouts"], video_backend="pyav")
    cols, table = ds.hf_dataset.with_format("numpy"), ds.hf_dataset.with_format("arrow")
    keys = [k for k, f in ds.meta.features.items() if f["dtype"] not in ("video", "image", "string")]
    assert "observation.state" in keys and "next.success" in keys
    for key in keys:
        want = np.asarray(cols[key], dtype=np.float32).reshape(len(cols), -1)
        got = column_array(table, cols, key)
        assert got.dtype == want.dtype and np.array_equal(got, want), key
