"""Benchmark: speed of the distilled progress model (issue 28, part 4), beside its targets and its peers.

Prints, in one run on this machine (CPU, 64 px frames), one table ``figure | measured | target | verdict``:

1. Offline scoring: ``ProgressRewardModel.progress_and_uncertainty`` on whole episodes of already-decoded
   uint8 frames (T, 3, 64, 64), in frames/s (best of ``repeats``, median beside it). Target >= 2,000
   frames/s. The model has the default sizes of ``ars.distill.distill_run.ModelSettings`` and random weights:
   its speed does not depend on the weights.
2. End to end: a LeRobot v3 video dataset written to a temp folder (``episodes`` x ``frames``, 64x64
   patterned frames, a 9-dim ``observation.state``), then per episode: open it through ``EpisodeCatalog``,
   decode its frames, resize them (``ars.distill.episodes.resize_frames``) and score. Frames/s and the
   decode share, reported (no target).
3. Online: ``ars.distill.online.ProgressModel``, ``reset(task)`` then ``step(frame, state)`` per frame:
   median and p95 ms per step. Target <= 5 ms.
4. Peers: the privileged scorer (simulator state, no model) on in-memory trajectories, in frames/s and
   episodes/s; ARS's cost per episode as the paper gives it (tab:ars-agent-usage, full ARS on LIBERO-Long);
   and the query and token counts of the ``sim_oracle`` TEST DOUBLE (scripted, not a VLM) driving the full
   ARS workflow, which say what the harness asks for, not what a VLM costs.

A bench reports and never asserts: the exit status is 0, and a missed target is printed as MISSED. Run:

    .venv/bin/python bench/bench_distill.py [--episodes 8] [--frames 120] [--repeats 5] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before tests/: its tests/ars folder must not shadow the package
sys.path.append(str(ROOT / "tests"))  # the fixture privileged states (factories.pick_place_states)

from ars.distill.configuration_progress import ProgressConfig  # noqa: E402
from ars.distill.distill_run import ModelSettings  # noqa: E402
from ars.distill.modeling_progress import ProgressRewardModel  # noqa: E402

CAMERA = "observation.images.main"
TASKS = (
    "pick up the red cube and place it on the target",
    "pick up the blue sphere and place it on the target",
)
PX, FPS, STATE_DIM = 64, 10, 9
TARGET_OFFLINE_FPS = 2000.0
TARGET_ONLINE_MS = 5.0
PAPER_ARS = {"queries": 24.9, "input_tokens": 980.6e3, "output_tokens": 21.1e3}  # tab:ars-agent-usage
ORACLE_BUDGET_S = 60.0


# -- inputs ---------------------------------------------------------------------------------------------


def patterned_frames(n: int, seed: int) -> np.ndarray:
    """uint8 (n, 64, 64, 3): a gradient background, a square moving across it and mild noise, so the
    video codec has real work (solid colours would flatter decoding)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:PX, 0:PX]
    base = np.stack([xx * 3, yy * 3, (xx + yy) * 2], axis=-1).astype(np.int16) % 256
    out = np.empty((n, PX, PX, 3), np.uint8)
    for i in range(n):
        img = base + rng.integers(-20, 21, size=base.shape, dtype=np.int16)
        x = int((PX - 16) * i / max(n - 1, 1))
        img[24:40, x : x + 16] = (230, 60, 40)
        out[i] = np.clip(img, 0, 255).astype(np.uint8)
    return out


def make_model() -> ProgressRewardModel:
    """A randomly initialised model of the default ``ModelSettings`` sizes (one camera, 9-dim state)."""
    m = ModelSettings()
    config = ProgressConfig(
        camera_keys=[CAMERA], state_key="observation.state", state_dim=STATE_DIM,
        image_size=m.image_size, tasks=list(TASKS), frame_stack=m.frame_stack, ensemble=m.ensemble,
        conv_channels=m.conv_channels, frame_dim=m.width, state_hidden=m.width, task_dim=m.task_dim,
        head_hidden=m.head_hidden, device="cpu",
    )  # fmt: skip
    torch.manual_seed(0)
    return ProgressRewardModel(config).eval()


def write_dataset(root: Path, n_episodes: int, n_frames: int) -> Path:
    """A LeRobot v3 video dataset with patterned frames, a state and the ManiSkill privileged features."""
    import datasets
    from factories import pick_place_states
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    os.environ.setdefault("SVT_LOG", "1")
    datasets.disable_progress_bars()
    features = {
        CAMERA: {"dtype": "video", "shape": (PX, PX, 3), "names": ["height", "width", "channels"]},
        "observation.state": {"dtype": "float32", "shape": (STATE_DIM,), "names": None},
        "action": {"dtype": "float32", "shape": (7,), "names": None},
    }
    ds = LeRobotDataset.create(
        "bench/distill", FPS, features, root=root, use_videos=True, video_backend="pyav"
    )
    rng = np.random.default_rng(1)
    for ep in range(n_episodes):
        frames = patterned_frames(n_frames, ep)
        tcp = pick_place_states(n_frames, ep % 3 != 2)["privileged.tcp_pos"]
        for i in range(n_frames):
            state = np.r_[tcp[i], rng.standard_normal(STATE_DIM - 3)].astype(np.float32)
            ds.add_frame(
                {
                    CAMERA: frames[i],
                    "observation.state": state,
                    "action": np.zeros(7, np.float32),
                    "task": TASKS[ep % 2],
                }
            )
        ds.save_episode(parallel_encoding=False)
    ds.finalize()
    return root


def memory_trajectories(n_episodes: int, n_frames: int) -> list:
    """In-memory trajectories holding the pick-and-place ``privileged.*`` features the privileged scorer
    (and the sim_oracle double) read, plus ``next.success``; successes and mid-carry drops alternate."""
    from factories import pick_place_states

    from ars.data.trajectory import Trajectory

    out = []
    for ep in range(n_episodes):
        feats = pick_place_states(n_frames, ep % 3 != 2)
        frames = patterned_frames(n_frames, ep)
        out.append(Trajectory.from_frames(frames, TASKS[ep % 2], FPS, features=feats, index=ep))
    return out


# -- timing ---------------------------------------------------------------------------------------------


def best_and_median(run: Callable[[], float], repeats: int) -> tuple[float, float]:
    """Seconds of ``repeats`` calls of ``run`` (each returns its own measured seconds): (best, median)."""
    seconds = [run() for _ in range(repeats)]
    return min(seconds), statistics.median(seconds)


def bench_offline(
    model: ProgressRewardModel, episodes: list[tuple[torch.Tensor, torch.Tensor, str]], repeats: int
) -> dict[str, float]:
    n = sum(len(f) for f, _, _ in episodes)

    def once() -> float:
        t0 = time.perf_counter()
        for frames, state, task in episodes:
            model.progress_and_uncertainty(frames, state, task)
        return time.perf_counter() - t0

    once()  # warm-up (allocator, kernels)
    best, median = best_and_median(once, repeats)
    return {"frames": n, "fps_best": n / best, "fps_median": n / median}


def bench_end_to_end(model: ProgressRewardModel, root: Path, repeats: int) -> dict[str, float]:
    from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec
    from ars.distill.episodes import resize_frames

    t0 = time.perf_counter()
    catalog = EpisodeCatalog([DatasetSpec("bench", "bench/distill", root)], CAMERA, OutcomeSpec("none"))
    catalog_s = time.perf_counter() - t0
    keys = catalog.keys()
    size = model.config.image_size
    runs: list[dict[str, float]] = []
    for _ in range(repeats + 1):  # the first run warms the page cache and the decoder libraries
        catalog.close()  # no video file left open from the previous run
        parts = {"open": 0.0, "decode": 0.0, "resize": 0.0, "score": 0.0}
        n = 0
        for key in keys:
            t = time.perf_counter()
            traj = catalog.open(key)
            state = traj.feature("observation.state")
            t_open = time.perf_counter()
            raw = traj.frames()
            t_dec = time.perf_counter()
            frames = resize_frames(raw, size)
            t_res = time.perf_counter()
            model.progress_and_uncertainty(frames, state, traj.instruction)
            t_end = time.perf_counter()
            parts["open"] += t_open - t
            parts["decode"] += t_dec - t_open
            parts["resize"] += t_res - t_dec
            parts["score"] += t_end - t_res
            n += traj.n_frames
        runs.append(parts | {"total": sum(parts.values()), "frames": n})
    catalog.close()
    timed = runs[1:]
    best = min(timed, key=lambda r: r["total"])
    median_total = statistics.median(r["total"] for r in timed)
    return {
        "frames": best["frames"],
        "episodes": len(keys),
        "catalog_s": catalog_s,
        "fps_best": best["frames"] / best["total"],
        "fps_median": best["frames"] / median_total,
        "decode_share": best["decode"] / best["total"],
        "open_share": best["open"] / best["total"],
        "resize_share": best["resize"] / best["total"],
        "score_share": best["score"] / best["total"],
        "decode_fps": best["frames"] / best["decode"],
    }


def bench_online(
    model: ProgressRewardModel, episodes: list[tuple[torch.Tensor, torch.Tensor, str]]
) -> dict[str, float]:
    from ars.distill.online import ProgressModel

    online = ProgressModel(model)

    def episode(frames: torch.Tensor, state: torch.Tensor, task: str) -> list[float]:
        online.reset(task)
        out = []
        for t in range(len(frames)):
            t0 = time.perf_counter()
            online.step(frames[t], state[t])
            out.append(time.perf_counter() - t0)
        return out

    episode(*episodes[0])  # warm-up
    steps = [s for ep in episodes for s in episode(*ep)]
    ms = np.asarray(steps) * 1000.0
    return {
        "steps": len(steps),
        "median_ms": float(np.median(ms)),
        "p95_ms": float(np.percentile(ms, 95)),
        "max_ms": float(ms.max()),
    }


def bench_privileged(trajectories: list, min_seconds: float = 0.5) -> dict[str, float]:
    from ars.scorers.privileged import PrivilegedScorer

    scorer = PrivilegedScorer()
    for traj in trajectories:
        s = scorer.score(traj)  # warm-up, and a check that the features are what it reads
        if s.status != "ok":
            raise RuntimeError(f"privileged scorer failed on the bench trajectories: {s.error}")
    passes, t0 = 0, time.perf_counter()
    while True:
        for traj in trajectories:
            scorer.score(traj)
        passes += 1
        elapsed = time.perf_counter() - t0
        if elapsed >= min_seconds:
            break
    n_frames = sum(t.n_frames for t in trajectories) * passes
    n_eps = len(trajectories) * passes
    return {"fps": n_frames / elapsed, "eps": n_eps / elapsed, "episodes": n_eps}


def bench_oracle(trajectories: list) -> dict[str, Any]:
    """The full ARS workflow with the sim_oracle TEST DOUBLE on each trajectory: its usage counts."""
    from ars.scorers import make_scorer

    scorer = make_scorer("ars", vlm={"name": "sim_oracle"}, workflow="full")
    rows, t0 = [], time.perf_counter()
    for traj in trajectories:
        s = scorer.score(traj)
        if s.status != "ok":
            return {"measured": False, "reason": f"the ARS run failed: {s.error}"}
        usage = s.usage or {}
        rows.append(
            {
                k: sum(int(a.get(k, 0)) for a in usage.values())
                for k in ("queries", "prompt_tokens", "completion_tokens", "unreported")
            }
        )
        if time.perf_counter() - t0 > ORACLE_BUDGET_S:
            break
    n = len(rows)
    mean = {k: sum(r[k] for r in rows) / n for k in rows[0]}
    return {"measured": True, "episodes": n, "seconds": time.perf_counter() - t0, **mean}


# -- report ---------------------------------------------------------------------------------------------


def verdict(ok: bool | None) -> str:
    return "-" if ok is None else ("met" if ok else "MISSED")


def print_table(rows: list[tuple[str, str, str, str]]) -> None:
    head = ("figure", "measured", "target", "met/missed")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(4)]
    line = " | ".join
    print(line(h.ljust(w) for h, w in zip(head, widths, strict=True)))
    print("-+-".join("-" * w for w in widths))
    for r in rows:
        print(line(c.ljust(w) for c, w in zip(r, widths, strict=True)))


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=8, help="episodes of the bench dataset (default 8)")
    ap.add_argument("--frames", type=int, default=120, help="frames per episode (default 120)")
    ap.add_argument("--repeats", type=int, default=5, help="timed passes per figure (default 5)")
    ap.add_argument("--oracle-episodes", type=int, default=2, help="episodes for the sim_oracle double")
    ap.add_argument("--json", type=Path, default=None, help="also dump the figures to this JSON file")
    args = ap.parse_args(argv)
    n_ep, n_fr, repeats = max(1, args.episodes), max(1, args.frames), max(1, args.repeats)

    started = time.perf_counter()
    print(
        f"bench_distill: {n_ep} episodes x {n_fr} frames at {PX} px, CPU, torch {torch.__version__}, "
        f"torch.get_num_threads() = {torch.get_num_threads()} (torch's default, left as is), "
        f"{os.cpu_count()} CPU(s)"
    )
    m = ModelSettings()
    model = make_model()
    n_params = sum(p.numel() for p in model.parameters())
    print(
        f"model: ModelSettings defaults (image {m.image_size}, stack {m.frame_stack}, ensemble {m.ensemble}, "
        f"channels {','.join(map(str, m.conv_channels))}, width {m.width}, heads "
        f"{','.join(map(str, m.head_hidden))}), {n_params:,} parameters, RANDOM weights (speed does not "
        f"depend on the weights)"
    )

    trajectories = memory_trajectories(n_ep, n_fr)
    decoded = [
        (
            torch.from_numpy(np.ascontiguousarray(t.frames().transpose(0, 3, 1, 2))),
            torch.from_numpy(
                np.c_[t.feature("privileged.tcp_pos"), np.zeros((t.n_frames, STATE_DIM - 3))]
            ).float(),
            t.instruction,
        )
        for t in trajectories
    ]

    offline = bench_offline(model, decoded, repeats)
    print(f"1. offline scoring done ({offline['frames']} frames per pass)")

    with tempfile.TemporaryDirectory(prefix="bench_distill_") as tmp:
        t0 = time.perf_counter()
        root = write_dataset(Path(tmp) / "videos", n_ep, n_fr)
        write_s = time.perf_counter() - t0
        e2e = bench_end_to_end(model, root, repeats)
    print(
        f"2. end to end done (dataset written in {write_s:.1f} s, not timed; catalog opened in "
        f"{e2e['catalog_s']:.2f} s, once, not in the figure)"
    )

    online = bench_online(model, decoded[: max(1, min(2, n_ep))])
    print(f"3. online done ({online['steps']} steps)")

    priv = bench_privileged(trajectories)
    print(f"4. privileged scorer done ({priv['episodes']} episodes scored)")
    try:
        oracle = bench_oracle(trajectories[: max(1, args.oracle_episodes)])
    except Exception as e:  # noqa: BLE001 - a bench reports what it could not measure
        oracle = {"measured": False, "reason": f"{type(e).__name__}: {e}"}
    print(
        "   sim_oracle double "
        + (
            f"done ({oracle['episodes']} episode(s) in {oracle['seconds']:.1f} s)"
            if oracle["measured"]
            else f"not measured: {oracle['reason']}"
        )
    )

    off_ok = offline["fps_best"] >= TARGET_OFFLINE_FPS
    on_ok = online["median_ms"] <= TARGET_ONLINE_MS
    on_p95_ok = online["p95_ms"] <= TARGET_ONLINE_MS
    rows: list[tuple[str, str, str, str]] = [
        (
            "1. distilled model, offline, decoded frames",
            f"{offline['fps_best']:,.0f} frames/s (median {offline['fps_median']:,.0f})",
            f">= {TARGET_OFFLINE_FPS:,.0f} frames/s",
            verdict(off_ok),
        ),
        (
            "2. distilled model, end to end (video)",
            f"{e2e['fps_best']:,.0f} frames/s (median {e2e['fps_median']:,.0f})",
            "reported, no target",
            verdict(None),
        ),
        (
            "   of which decoding",
            f"{e2e['decode_share']:.0%} of the time ({e2e['decode_fps']:,.0f} frames/s alone)",
            "reported",
            verdict(None),
        ),
        (
            "   of which open+state / resize / score",
            f"{e2e['open_share']:.0%} / {e2e['resize_share']:.0%} / {e2e['score_share']:.0%}",
            "reported",
            verdict(None),
        ),
        (
            "3. distilled model, online step, median",
            f"{online['median_ms']:.2f} ms",
            f"<= {TARGET_ONLINE_MS:g} ms",
            verdict(on_ok),
        ),
        (
            "   online step, p95 (max)",
            f"{online['p95_ms']:.2f} ms ({online['max_ms']:.2f})",
            f"<= {TARGET_ONLINE_MS:g} ms",
            verdict(on_p95_ok),
        ),
        (
            "4. peer: privileged scorer (in-memory sim state)",
            f"{priv['fps']:,.0f} frames/s, {priv['eps']:,.0f} episodes/s",
            "peer",
            verdict(None),
        ),
        (
            "   peer: full ARS, paper, tab:ars-agent-usage",
            f"{PAPER_ARS['queries']:g} queries, {PAPER_ARS['input_tokens'] / 1e3:.1f} K input + "
            f"{PAPER_ARS['output_tokens'] / 1e3:.1f} K output tokens per episode (LIBERO-Long)",
            "peer",
            verdict(None),
        ),
    ]
    if oracle["measured"]:
        tokens = (
            f"{oracle['prompt_tokens']:,.0f} input + {oracle['completion_tokens']:,.0f} output tokens "
            f"(reports none for {oracle['unreported']:g})"
        )
        rows.append(
            (
                "   peer: ARS, sim_oracle TEST DOUBLE (scripted, not a VLM)",
                f"{oracle['queries']:g} queries, {tokens}, per episode ({n_fr} frames)",
                "peer, not a VLM cost",
                verdict(None),
            )
        )
    else:
        rows.append(
            (
                "   peer: ARS, sim_oracle TEST DOUBLE (scripted, not a VLM)",
                f"not measured: {oracle['reason']}",
                "peer",
                verdict(None),
            )
        )
    print()
    print_table(rows)
    missed = [name for name, ok in (("offline frames/s", off_ok), ("online median", on_ok),
                                    ("online p95", on_p95_ok)) if not ok]  # fmt: skip
    print()
    print("MISSED: " + ", ".join(missed) if missed else "all targets met")
    print(f"bench took {time.perf_counter() - started:.0f} s")
    if args.json is not None:
        figures = {
            "machine": {"cpus": os.cpu_count(), "torch_threads": torch.get_num_threads()},
            "size": {"episodes": n_ep, "frames": n_fr, "px": PX, "repeats": repeats},
            "offline": offline | {"target_fps": TARGET_OFFLINE_FPS, "met": off_ok},
            "end_to_end": e2e,
            "online": online | {"target_ms": TARGET_ONLINE_MS, "met": on_ok, "p95_met": on_p95_ok},
            "privileged": priv,
            "ars_paper": PAPER_ARS | {"source": "paper, tab:ars-agent-usage (full ARS total, LIBERO-Long)"},
            "ars_sim_oracle": oracle | {"label": "sim_oracle TEST DOUBLE (scripted, not a VLM)"},
        }
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
        print(f"figures: {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
