"""Decoding chosen frames: the pixels LeRobot's decoder gives, original indices, little decoding."""

import numpy as np
import pytest
from factories import CAMERA, frame_value

from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec
from ars.data.video_decoder import MissingFrameError, VideoDecoder
from ars.data.video_pool import VideoPool


def rollouts(tiny_data) -> LeRobotEpisodes:
    return LeRobotEpisodes(DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]), CAMERA, OutcomeSpec())


def video_of(part: LeRobotEpisodes, local: int):
    ep = part.episodes[local]
    path = part.spec.root / part.ds.meta.get_video_file_path(local, CAMERA)
    return path, float(ep[f"videos/{CAMERA}/from_timestamp"])


def test_frames_match_lerobot_decoding_in_a_shared_file(tiny_data):
    from lerobot.datasets.video_utils import decode_video_frames

    part = rollouts(tiny_data)
    rng = np.random.default_rng(0)
    for local in (0, 1, 2):  # three episodes, one file: each from its own timestamp
        traj = part.open(local)
        path, t0 = video_of(part, local)
        for _ in range(6):
            idx = np.unique(rng.integers(0, traj.n_frames, size=rng.integers(1, traj.n_frames + 1)))
            stamps = [t0 + float(i) / traj.fps for i in idx]
            want = decode_video_frames(path, stamps, 0.5 / traj.fps, backend="pyav", return_uint8=True)
            got = traj.frames_at(idx)
            assert np.array_equal(got, want.permute(0, 2, 3, 1).numpy())
            red = got[..., 0].reshape(len(idx), -1).mean(axis=1)
            assert np.allclose(red, [frame_value(i) for i in idx], atol=6)
    part.close()


def synthetic_video(path, n: int, gop: int, fps: int = 10):
    """An mpeg4 video of n 32x32 frames, frame i filled with 4 * i, a keyframe every ``gop`` frames."""
    import av

    with av.open(str(path), "w") as c:
        s = c.add_stream("mpeg4", rate=fps)
        s.width = s.height = 32
        s.pix_fmt = "yuv420p"
        s.codec_context.gop_size = gop
        s.codec_context.max_b_frames = 0
        s.codec_context.qmin = s.codec_context.qmax = 2
        for i in range(n):
            img = np.full((32, 32, 3), 4 * i, np.uint8)
            for p in s.encode(av.VideoFrame.from_ndarray(img, format="rgb24")):
                c.mux(p)
        for p in s.encode():
            c.mux(p)
    return path


@pytest.mark.parametrize("gop", [2, 12])
def test_sparse_frames_decode_few_frames_and_never_a_gop_twice(tmp_path, gop):
    path = synthetic_video(tmp_path / "v.mp4", n=60, gop=gop)
    dec = VideoDecoder(path, fps=10)
    idx = [1, 9, 14, 15, 33, 58]
    got = dec.frames_at_times([i / 10 for i in idx])
    assert np.allclose(got.reshape(len(idx), -1).mean(axis=1), [4 * i for i in idx], atol=3)
    assert dec.decoded < 59  # less than decoding forward from frame 0 to 58
    # at most the frames from each target's keyframe up to it, plus what the learning run costs
    assert dec.decoded <= sum(i % gop + 1 for i in idx) + gop
    dec.close()


def test_a_timestamp_without_a_frame_is_an_error(tmp_path):
    dec = VideoDecoder(synthetic_video(tmp_path / "v.mp4", n=10, gop=5), fps=10)
    with pytest.raises(MissingFrameError, match="no frame within"):
        dec.frames_at_times([0.3, 2.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        dec.frames_at_times([0.3, 0.3])
    assert dec.frames_at_times([0.4])[0].mean() == pytest.approx(16, abs=3)  # usable after an error
    dec.close()


def test_the_pool_reuses_open_files_and_keeps_few(tmp_path):
    paths = [synthetic_video(tmp_path / f"v{i}.mp4", n=4, gop=2) for i in range(3)]
    pool = VideoPool(max_open=2)
    with pool.borrow(paths[0], 10) as a:
        with pool.borrow(paths[0], 10) as b:  # the same file while lent: another decoder
            assert b is not a
    with pool.borrow(paths[0], 10) as again:
        assert again in (a, b)
    for p in paths:
        with pool.borrow(p, 10) as d:
            d.frames_at_times([0.1])
    assert pool.idle() == 2
    pool.close()
    assert pool.idle() == 0
