"""Benchmarks of the ARS harness (no model). Prints figures; run by hand or with `make bench`:

    .venv/bin/python bench/bench_ars_harness.py

1. ``inspect_visual`` latency (p50/p95) on a 520-frame 256x256 LeRobot video: a 16-frame tile, with and
   without a crop, through the real decoder. Cold (a fresh session, no file open, nothing decoded or
   drawn before) against the target p50 <= 20 ms, and warm (the same call again in the session, frames
   from its cache); peers: the previous path (LeRobot's ``decode_video_frames`` and a PIL label drawn per
   frame) and decoding the whole video per call.
2. Harness time per trajectory beside model time: the sim_oracle test double driving the full workflow
   on a 390-frame trajectory (all of it is harness + decoding, since the oracle answers instantly).
3. Input tokens per trajectory for one inspection plan with and without the media retention policy
   (offline Qwen3-VL token rule).
"""

from __future__ import annotations

import asyncio
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.append(str(Path(__file__).resolve().parents[1] / "tests"))


TARGET_COLD_P50_MS = 20.0


def _p(xs: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(xs) * 1000, q))


def _old_tile(frames: np.ndarray, indices: list[int]) -> np.ndarray:
    """The tile as the harness drew it before: a PIL image, ImageDraw and default font per frame."""
    from PIL import Image, ImageDraw

    cells = []
    for f, i in zip(frames, indices, strict=True):
        im = Image.fromarray(f)
        d = ImageDraw.Draw(im)
        box = d.textbbox((0, 0), f"f{i}")
        d.rectangle((0, 0, box[2] + 3, box[3] + 3), fill=(0, 0, 0))
        d.text((2, 1), f"f{i}", fill=(255, 255, 0))
        cells.append(np.asarray(im))
    return np.concatenate([np.concatenate(cells[r : r + 4], axis=1) for r in range(0, len(cells), 4)])


def bench_inspect(tmp: Path) -> None:
    """Cold: each interval in a fresh session with no file open and no label drawn, so the call opens the
    video, decodes its frames and draws its labels. Warm: the same call again in that session."""
    from factories import TASK_A, make_dataset
    from lerobot.datasets.video_utils import decode_video_frames

    from ars.agent.session import open_session
    from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec
    from ars.harness.evidence import sample_frames
    from ars.harness.labels import label_patch

    root = make_dataset(tmp / "long", [dict(n=520, task=TASK_A)], repo_id="bench/long", image_size=256)
    episodes = LeRobotEpisodes(DatasetSpec("b", "bench/long", root), "observation.images.main", OutcomeSpec())
    traj = episodes.open(0)
    starts = np.random.default_rng(0).integers(0, 520 - 64, size=20)
    print(
        f"inspect_visual, 16-frame tile of a 64-frame interval, {traj.n_frames}-frame "
        f"{traj.size[1]}x{traj.size[0]} LeRobot video, {len(starts)} distinct intervals:"
    )
    open_session(traj).call("inspect_visual", {"start": 0, "end": 63})  # imports and first-use set-up
    for label, extra in (("tile 16", {}), ("tile 16 + crop", {"crop": [0.25, 0.25, 0.75, 0.75]})):
        cold, warm, hits = [], [], 0
        for a in starts:
            args = {"start": int(a), "end": int(a) + 63, "num_frames": 16, **extra}
            episodes.close()  # no video file open
            label_patch.cache_clear()  # no label drawn
            s = open_session(episodes.open(0))
            t0 = time.perf_counter()
            out = s.call("inspect_visual", args)
            cold.append(time.perf_counter() - t0)
            assert out["ok"], out["message"]
            for _ in range(3):
                t0 = time.perf_counter()
                s.call("inspect_visual", args)
                warm.append(time.perf_counter() - t0)
            hits += s.state.frames.hits
        verdict = "PASS" if _p(cold, 50) <= TARGET_COLD_P50_MS else "FAIL"
        print(
            f"  {label:15s} cold p50 {_p(cold, 50):5.1f} ms  p95 {_p(cold, 95):5.1f} ms "
            f"(target p50 <= {TARGET_COLD_P50_MS:g} ms: {verdict});  "
            f"warm p50 {_p(warm, 50):5.1f} ms  p95 {_p(warm, 95):5.1f} ms ({hits} frames from the cache)"
        )
    cam = "observation.images.main"
    video = root / episodes.ds.meta.get_video_file_path(0, cam)
    t_start = float(episodes.episodes[0][f"videos/{cam}/from_timestamp"])
    before = []
    for a in starts:
        frames = sample_frames(int(a), int(a) + 63, 16)
        t0 = time.perf_counter()
        stamps = [t_start + float(i) / traj.fps for i in frames]
        px = decode_video_frames(video, stamps, 0.5 / traj.fps, backend="pyav", return_uint8=True)
        _old_tile(px.permute(0, 2, 3, 1).numpy(), frames)
        before.append(time.perf_counter() - t0)
    print(
        f"  peer: previous path (LeRobot decode_video_frames + PIL label per frame, per call) "
        f"p50 {_p(before, 50):5.1f} ms  p95 {_p(before, 95):5.1f} ms"
    )
    whole = []
    for a in starts[:8]:
        t0 = time.perf_counter()
        all_frames = traj.frames(0, traj.last_frame)
        _ = all_frames[np.linspace(a, a + 63, 16).round().astype(int)]
        whole.append(time.perf_counter() - t0)
    print(
        f"  peer: decode the whole video per call (decode only)            "
        f"p50 {_p(whole, 50):5.1f} ms  p95 {_p(whole, 95):5.1f} ms"
    )
    episodes.close()


def bench_harness_time(tmp: Path) -> None:
    from factories import TASK_A, make_dataset

    from ars.agent.loop import run_session
    from ars.agent.session import open_session
    from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec
    from ars.scorers.sim_oracle import SimOracleClient

    root = make_dataset(tmp / "mid", [dict(n=390, task=TASK_A)], repo_id="bench/mid", image_size=128)
    traj = LeRobotEpisodes(
        DatasetSpec("b", "bench/mid", root), "observation.images.main", OutcomeSpec()
    ).open(0)
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        score = asyncio.run(run_session(open_session(traj), SimOracleClient(traj)))
        times.append(time.perf_counter() - t0)
        assert score.status == "ok", score.error
    q = sum(u["queries"] for u in score.usage.values())
    print(
        f"harness per 390-frame trajectory (sim_oracle, {q} queries, {len(score.trace)} tool calls): "
        f"{np.median(times):.2f} s median; model time 0 s (the oracle answers at once). A real model adds "
        "its latency per query, e.g. 25 queries x 20 s = 500 s."
    )


def bench_retention() -> None:
    from ars.agent.media_retention import MediaSlot, retain
    from ars.vlm.messages import image_part
    from ars.vlm.tokens import count_message_tokens, get_family

    fam = get_family("qwen3-vl")
    tile = np.zeros((512, 512, 3), np.uint8)
    history: list[dict] = [{"role": "system", "content": "x" * 4000}, {"role": "user", "content": "y" * 500}]
    slots: list[MediaSlot] = []
    totals = {"keep all": 0, "keep 6": 0, "keep 2": 0}
    for i in range(24):  # 24 queries, one 512x512 tile returned by each
        for name, keep in (("keep all", 10**6), ("keep 6", 6), ("keep 2", 2)):
            totals[name] += count_message_tokens(retain(history, slots, keep), None, fam)
        history.append({"role": "assistant", "content": "", "tool_calls": []})
        history.append(
            {
                "role": "tool",
                "tool_call_id": str(i),
                "content": [{"type": "text", "text": f"ev{i}"}, image_part(tile)],
            }
        )
        slots.append(MediaSlot(len(history) - 1, f"ev{i}", (i, i + 1)))
    for name, tok in totals.items():
        print(f"input tokens per trajectory, 24 queries x one 512x512 tile, {name:8s}: {tok:>10,}")


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        bench_inspect(Path(d))
        bench_harness_time(Path(d))
    bench_retention()


if __name__ == "__main__":
    main()
