"""StratifiedSampler: ratio, pools, purity in (seed, step), resume, rank sharding, bad settings."""

import numpy as np
import pytest

from policy.sampler import SamplerError, StratifiedSampler


def test_ratio_within_tolerance_over_many_draws():
    s = StratifiedSampler({"demo": 50, "rollout": 400}, {"demo": 1, "rollout": 1}, seed=0)
    draws = s.take(20000)
    frac = np.mean([p == "demo" for p, _ in draws])
    assert abs(frac - 0.5) < 0.015  # 4.2 standard deviations of a binomial at n = 20000
    s3 = StratifiedSampler({"demo": 50, "rollout": 400}, {"demo": 1, "rollout": 3}, seed=1)
    assert abs(np.mean([p == "demo" for p, _ in s3.take(20000)]) - 0.25) < 0.015


def test_uniform_within_each_pool_and_only_valid_indices():
    s = StratifiedSampler({"demo": 7, "rollout": 13}, {"demo": 1, "rollout": 1}, seed=3)
    draws = s.take(26000)
    for pool, n in (("demo", 7), ("rollout", 13)):
        idx = np.array([i for p, i in draws if p == pool])
        assert idx.min() == 0 and idx.max() == n - 1
        counts = np.bincount(idx, minlength=n)
        assert counts.min() > 0.85 * counts.mean() and counts.max() < 1.15 * counts.mean()


def test_single_pool_mode_draws_rollouts_only():
    s = StratifiedSampler({"demo": 10, "rollout": 5}, {"rollout": 1}, seed=0)
    assert {p for p, _ in s.take(1000)} == {"rollout"}
    s0 = StratifiedSampler({"demo": 0, "rollout": 5}, {"demo": 0, "rollout": 1}, seed=0)
    assert {p for p, _ in s0.take(100)} == {"rollout"}


def test_stream_is_a_pure_function_of_seed_and_step():
    a = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=42)
    b = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=42)
    first = a.take(5000)
    assert first == b.take(5000)
    assert a.draw(4321) == first[4321]
    c = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=43)
    assert c.take(100) != first[:100]


def test_resume_reproduces_the_stream():
    full = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=5).take(9000)
    s = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=5)
    head = s.take(4100)  # crosses an RNG block boundary
    state = s.state_dict()
    resumed = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=5)
    resumed.load_state_dict(state)
    assert head + resumed.take(4900) == full


def test_ranks_draw_disjoint_shards_that_make_up_the_global_stream():
    sizes, ratio = {"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}
    full = StratifiedSampler(sizes, ratio, seed=7).take(3000)
    shards = [StratifiedSampler(sizes, ratio, seed=7, rank=r, world_size=3).take(1000) for r in range(3)]
    for r in range(3):
        assert shards[r] == full[r::3]
    positions = [set(range(r, 3000, 3)) for r in range(3)]
    assert not (positions[0] & positions[1]) and not (positions[1] & positions[2])


def test_state_from_another_setup_is_refused():
    s = StratifiedSampler({"demo": 9, "rollout": 99}, {"demo": 1, "rollout": 1}, seed=5)
    other = StratifiedSampler({"demo": 9, "rollout": 98}, {"demo": 1, "rollout": 1}, seed=5)
    with pytest.raises(SamplerError, match="sizes"):
        other.load_state_dict(s.state_dict())


@pytest.mark.parametrize(
    "sizes, ratio, kw, match",
    [
        ({"demo": 0, "rollout": 5}, {"demo": 1, "rollout": 1}, {}, "pool 'demo' is empty"),
        ({"rollout": 5}, {"demo": 1}, {}, r"unknown pool\(s\) \['demo'\]"),
        ({"rollout": 5}, {"rollout": -1}, {}, "ratio\\['rollout'\\]"),
        ({"rollout": 5}, {"rollout": 0}, {}, "every pool has ratio 0"),
        ({"rollout": 5}, {"rollout": 1}, {"rank": 2, "world_size": 2}, "rank"),
    ],
)
def test_bad_settings_name_the_problem(sizes, ratio, kw, match):
    with pytest.raises(SamplerError, match=match):
        StratifiedSampler(sizes, ratio, seed=0, **kw)
