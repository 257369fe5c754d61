"""Benchmarks of the ARS harness (no model). Prints figures; run by hand or with `make bench`:

    .venv/bin/python bench/bench_ars_harness.py

1. ``inspect_visual`` latency (p50/p95) on a 520-frame 256x256 LeRobot video: a 16-frame tile, with and
   without a crop, through the real decoder (LeRobot's PyAV path), against decoding the whole video per
   call and picking the frames.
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


def _pct(xs: list[float]) -> str:
    a = np.asarray(xs) * 1000
    return f"p50 {np.percentile(a, 50):7.1f} ms  p95 {np.percentile(a, 95):7.1f} ms"


def bench_inspect(tmp: Path) -> None:
    from factories import TASK_A, make_dataset

    from ars.agent.session import open_session
    from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec

    root = make_dataset(tmp / "long", [dict(n=520, task=TASK_A)], repo_id="bench/long", image_size=256)
    traj = LeRobotEpisodes(
        DatasetSpec("b", "bench/long", root), "observation.images.main", OutcomeSpec()
    ).open(0)
    rng = np.random.default_rng(0)
    starts = rng.integers(0, 520 - 64, size=20)
    for label, extra in (("tile 16", {}), ("tile 16 + crop", {"crop": [0.25, 0.25, 0.75, 0.75]})):
        s = open_session(traj)
        times = []
        for a in starts:
            t0 = time.perf_counter()
            out = s.call("inspect_visual", {"start": int(a), "end": int(a) + 63, "num_frames": 16, **extra})
            times.append(time.perf_counter() - t0)
            assert out["ok"], out["message"]
        print(f"inspect_visual {label:16s} {_pct(times)}")
    times = []
    for a in starts[:8]:
        t0 = time.perf_counter()
        whole = traj.frames(0, traj.last_frame)
        _ = whole[np.linspace(a, a + 63, 16).round().astype(int)]
        times.append(time.perf_counter() - t0)
    print(f"decode whole video per call   {_pct(times)}")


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
