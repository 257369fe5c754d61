"""Chunk pools from a selection table; with the sampler only kept chunks are ever drawn."""

import pandas as pd
import pytest

from policy.chunk_pools import ChunkPools, PoolError
from policy.sampler import StratifiedSampler


def selection():
    return pd.DataFrame(
        {
            "episode_index": [0, 0, 0, 1, 1, 2, 2],
            "frame_index": [0, 1, 2, 0, 1, 0, 1],
            "progress": [0.1] * 7,
            "delta": [0.1, -0.1, 0.2, 0.0, 0.3, float("nan"), float("nan")],
            "kept": [True, False, True, False, True, True, True],
            "source": ["rollout"] * 5 + ["demo"] * 2,
            "dataset": ["r"] * 5 + ["d"] * 2,
            "dataset_episode_index": [0, 0, 0, 1, 1, 0, 0],
        }
    )


def test_pools_hold_only_kept_chunks_in_order():
    pools = ChunkPools.from_selection(selection())
    assert pools.sizes() == {"demo": 2, "rollout": 3}
    assert [pools.chunk("rollout", i).start for i in range(3)] == [0, 2, 1]
    assert pools.chunk("rollout", 2).episode_index == 1 and pools.chunk("demo", 0).dataset == "d"


def test_sampler_over_pools_draws_only_kept_chunks():
    sel = selection()
    pools = ChunkPools.from_selection(sel)
    kept = {(r.episode_index, r.frame_index) for r in sel[sel.kept].itertuples()}
    s = StratifiedSampler(pools.sizes(), {"demo": 1, "rollout": 1}, seed=0)
    drawn = {(c.episode_index, c.start) for c in (pools.chunk(p, i) for p, i in s.take(500))}
    assert drawn == kept


def test_bad_selection_tables_are_named():
    with pytest.raises(PoolError, match=r"lacks column\(s\) \['kept'\]"):
        ChunkPools.from_selection(selection().drop(columns="kept"))
    bad = selection()
    bad.loc[0, "source"] = "teleop"
    with pytest.raises(PoolError, match="unknown source"):
        ChunkPools.from_selection(bad)
