"""The curate stage with each baseline preset (curation=gvl, topreward, external) on the tiny fixture
datasets, through Hydra. GVL and TOPReward talk to the loopback server (a scripted TEST DOUBLE with
canned answers, not a model) via vlm=openai_compatible; external reads a sparse file."""

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
from factories import curate_on_fixture
from loopback_server import ScriptedOpenAIServer, completion, image_count

from ars.scoring import stage_curate
from ars.vlm.preflight import QUICK_PROMPT

LENGTHS = {2: 30, 3: 26, 4: 4}  # global episode index -> frames, the fixture's rollouts


def _endpoint(url):
    return ["vlm=openai_compatible", f"vlm.base_url={url}", "vlm.model=test-model", "vlm.backoff_s=0.01"]


def _progress(tmp_path):
    return pd.read_parquet(tmp_path / "run" / "curate" / "progress.parquet")


def scoring_bodies(server):
    """The chat requests after the batch's quick endpoint check (which is asserted to come first)."""
    first = server.chat_bodies[0]["messages"]
    assert first == [{"role": "user", "content": QUICK_PROMPT}]
    return server.chat_bodies[1:]


def by_label(body):
    n = image_count(body)
    return completion("\n".join(f"Frame {k}: {round(100 * (k - 1) / (n - 1))}%" for k in range(2, n + 1)))


def test_curate_with_gvl(tiny_data, tmp_path):
    with ScriptedOpenAIServer(default=by_label) as server:
        cfg, result = curate_on_fixture(tiny_data, tmp_path, ["curation=gvl", *_endpoint(server.url)])
        bodies = scoring_bodies(server)
        assert len(bodies) == 3 and sorted(map(image_count, bodies)) == [4, 26, 30]
        again = stage_curate.run(cfg, tmp_path / "run")  # cached: no new requests, no endpoint check
        assert len(server.chat_bodies) == 4 and again["retained_ratio"] == result["retained_ratio"]
    assert result["n_failed_episodes"] == 0 and result["scorer"]["scorer"] == "gvl"
    prog = _progress(tmp_path)
    for ep, n in LENGTHS.items():
        g = prog[prog.episode_index == ep]
        assert list(g.frame_index) == list(range(n)) and g.progress.iloc[0] == 0.0
        expected = sorted(round(100 * (k - 1) / (n - 1)) / 100 for k in range(1, n + 1))
        assert sorted(g.progress) == expected  # every label landed on exactly one frame


def test_curate_with_topreward(tiny_data, tmp_path):
    def rising(body):  # log P(True) = n - 30 for a prefix of n frames: linear progress n / 30
        lp = min(0.0, image_count(body) - 30.0)
        return completion("True", logprobs=[[("True", lp), ("False", -12.0)]])

    with ScriptedOpenAIServer(default=rising) as server:
        _, result = curate_on_fixture(tiny_data, tmp_path, ["curation=topreward", *_endpoint(server.url)])
        assert len(scoring_bodies(server)) == sum(LENGTHS.values())  # one query per prefix
    assert result["n_failed_episodes"] == 0
    prog = _progress(tmp_path)
    np.testing.assert_allclose(prog.progress, (prog.frame_index + 1) / 30)
    assert result["retained_ratio"] == 1.0  # strictly rising curves: every chunk has Δ > 0


def test_curate_with_external_sparse_frames(tiny_data, tmp_path):
    native = {0: ([0, 10, 20, 29], [0, 20, 20, 90]), 1: ([0, 12, 25], [0, 50, 40]), 2: ([0, 3], [0, 100])}
    rows = [
        {"dataset": "r", "dataset_episode_index": ep, "frame_index": f, "raw": v}
        for ep, (frames, values) in native.items()
        for f, v in zip(frames, values, strict=True)
    ]
    pd.DataFrame(rows).to_parquet(tmp_path / "r2vlm.parquet")
    overrides = [
        "curation=external",
        f"curation.scorer.params.file={tmp_path / 'r2vlm.parquet'}",
        "curation.scorer.params.model=r2vlm",
    ]
    _, result = curate_on_fixture(tiny_data, tmp_path, overrides)
    assert result["n_failed_episodes"] == 0
    prog = _progress(tmp_path)
    assert (
        pq.read_schema(tmp_path / "run" / "curate" / "progress.parquet").metadata[b"points_scale"] == b"100"
    )
    for local, (frames, values) in native.items():  # only the native frames are written
        g = prog[prog.dataset_episode_index == local]
        assert list(g.frame_index) == frames and list(g.points) == values
        assert list(g.progress) == [v / 100 for v in values]
    sel = pd.read_parquet(tmp_path / "run" / "curate" / "selection.parquet")
    g = sel[sel.episode_index == 2]  # rollout 0: interpolated between its native frames for curation
    dense = np.interp(np.arange(30), *native[0]) / 100
    np.testing.assert_allclose(g.progress, dense[: len(g)])
    assert list(g.kept) == [bool(dense[t + 5] - dense[t] > 0) for t in g.frame_index]
    assert g.kept.sum() == 19 and not g.kept.iloc[10:16].any()  # the flat stretch 10..20 is dropped
