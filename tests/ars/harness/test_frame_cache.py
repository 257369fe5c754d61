"""The session's frame cache: bounded bytes, LRU eviction, decode only what is missing, same pixels warm."""

import numpy as np
import pytest
from factories import CAMERA, frame_value

from ars.agent.session import open_session
from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec
from ars.harness.frame_cache import FrameCache

FRAME_BYTES = 4 * 4 * 3  # the frames below: (4, 4, 3) uint8


class CountingLoader:
    """Frames whose pixels all equal their index; records every request."""

    def __init__(self, n: int = 50) -> None:
        self.frames = np.repeat(np.arange(n, dtype=np.uint8), 48).reshape(n, 4, 4, 3)
        self.calls: list[list[int]] = []

    def __call__(self, idx: np.ndarray) -> np.ndarray:
        self.calls.append(idx.tolist())
        return self.frames[idx]


def test_only_missing_frames_are_decoded_sorted_and_once():
    load = CountingLoader()
    cache = FrameCache(load, max_bytes=10**6)
    out = cache.frames_at([7, 3, 7, 5])
    assert out[:, 0, 0, 0].tolist() == [7, 3, 7, 5]
    assert load.calls == [[3, 5, 7]]
    out = cache.frames_at([9, 5, 1])
    assert out[:, 0, 0, 0].tolist() == [9, 5, 1]
    assert load.calls[-1] == [1, 9]
    assert (cache.hits, cache.misses) == (1, 5)
    cache.frames_at([1, 3, 5, 7, 9])
    assert len(load.calls) == 2  # all held: no decode


def test_the_byte_cap_holds_and_the_least_recently_used_frame_goes_first():
    load = CountingLoader()
    cache = FrameCache(load, max_bytes=3 * FRAME_BYTES)
    cache.frames_at([0, 1, 2])
    assert cache.nbytes == 3 * FRAME_BYTES and len(cache) == 3
    cache.frames_at([0])  # 0 is now the most recently used
    cache.frames_at([3])  # evicts 1, the least recently used
    assert sorted(i for i in range(5) if i in cache) == [0, 2, 3]
    assert cache.nbytes <= cache.max_bytes
    big = cache.frames_at(list(range(10, 20)))  # more than the cap in one call: all returned, 3 held
    assert big[:, 0, 0, 0].tolist() == list(range(10, 20))
    assert len(cache) == 3 and cache.nbytes == 3 * FRAME_BYTES
    assert sorted(i for i in range(30) if i in cache) == [17, 18, 19]


def test_a_zero_cap_keeps_nothing():
    load = CountingLoader()
    cache = FrameCache(load, max_bytes=0)
    cache.frames_at([1, 2])
    cache.frames_at([1, 2])
    assert len(load.calls) == 2 and len(cache) == 0 and cache.nbytes == 0
    with pytest.raises(ValueError, match="max_bytes must be >= 0"):
        FrameCache(load, max_bytes=-1)


def test_callers_get_copies_and_cannot_change_what_is_held():
    cache = FrameCache(CountingLoader(), max_bytes=10**6)
    first = cache.frames_at([4])
    first[...] = 200
    assert cache.frames_at([4])[0, 0, 0, 0] == 4
    assert cache.frames_at([]).shape == (0, 4, 4, 3)


def test_the_cap_is_a_session_setting():
    load = CountingLoader(20)
    from ars.data.trajectory import Trajectory

    traj = Trajectory.from_frames(load.frames, "stack the cubes")
    s = open_session(traj, frame_cache_bytes=2 * FRAME_BYTES)
    assert s.state.frames.max_bytes == 2 * FRAME_BYTES
    assert s.call("inspect_visual", {"start": 0, "end": 19, "num_frames": 5})["ok"]
    assert s.state.frames.nbytes <= 2 * FRAME_BYTES


@pytest.mark.parametrize("extra", [{}, {"crop": [0.25, 0.0, 1.0, 0.5]}, {"mode": "clip"}])
def test_warm_calls_show_the_same_pixels_of_the_original_frames(tiny_data, extra):
    part = LeRobotEpisodes(DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]), CAMERA, OutcomeSpec())
    traj = part.open(1)  # the second episode of its video file: frames are picked by timestamp in it
    s = open_session(traj)
    args = {"start": 3, "end": 21, "num_frames": 7, **extra}
    cold = s.call("inspect_visual", args)
    misses = s.state.frames.misses
    warm = s.call("inspect_visual", args)
    assert cold["data"]["frame_indices"] == warm["data"]["frame_indices"] == [3, 6, 9, 12, 15, 18, 21]
    assert s.state.frames.misses == misses and s.state.frames.hits == 7  # nothing decoded again
    assert len(cold["media"]) == len(warm["media"])
    for a, b in zip(cold["media"], warm["media"], strict=True):
        assert np.array_equal(a, b)
    held = s.state.frames.frames_at(cold["data"]["frame_indices"])
    red = held[..., 0].reshape(7, -1).mean(axis=1)
    assert np.allclose(red, [frame_value(i) for i in range(3, 22, 3)], atol=6)
    assert np.array_equal(held, traj.frames_at(np.arange(3, 22, 3)))  # same as a fresh decode
    part.close()
