"""Benchmark of the ManiSkill demo-data build: seconds per episode to simulate, render and write.

    .venv/bin/python bench/bench_demo_generation.py [--image-size 128] [--sample 3]
        [--demos 20] [--rollouts 40]

1. simulates all ``demos + rollouts`` episodes without rendering (exact frame counts, physics time);
2. renders ``sample`` demos and ``sample`` rollouts (per-frame render cost);
3. writes those sampled episodes as LeRobot datasets (per-frame write cost);
then projects the time of the full build (shader warm-up + physics + render + write).
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from sim_eval.datagen.lerobot_writer import write_dataset
from sim_eval.maniskill.features import FPS
from sim_eval.maniskill.recording import render_main
from sim_eval.maniskill.rollout import episode_seed, simulate_episode
from sim_eval.maniskill.scene import make_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--image-size", type=int, default=128)
    parser.add_argument("--sample", type=int, default=3, help="rendered episodes per source")
    parser.add_argument("--demos", type=int, default=20)
    parser.add_argument("--rollouts", type=int, default=40)
    args = parser.parse_args()
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)

    t0 = time.perf_counter()
    env = make_env(args.image_size)
    env.reset(seed=0)
    render_main(env)
    warmup = time.perf_counter() - t0

    episodes = [("demo", i) for i in range(args.demos)] + [("rollout", i) for i in range(args.rollouts)]
    frames: dict[str, list[int]] = {"demo": [], "rollout": []}
    t0 = time.perf_counter()
    for source, i in episodes:
        record, _ = simulate_episode(env, source, episode_seed(0, source, i), render=False)
        frames[source].append(record.num_frames)
    physics = time.perf_counter() - t0
    total_frames = sum(map(sum, frames.values()))

    sampled: dict[str, list] = {"demo": [], "rollout": []}
    render_s, render_frames = 0.0, 0
    for source in sampled:
        for i in range(args.sample):
            record, spent = simulate_episode(env, source, episode_seed(0, source, i))
            sampled[source].append(record)
            render_s += spent["render"]
            render_frames += record.num_frames
    env.close()

    write_s, write_frames = 0.0, 0
    with tempfile.TemporaryDirectory() as tmp:
        for source, records in sampled.items():
            t0 = time.perf_counter()
            write_dataset(records, Path(tmp) / source, f"bench/{source}", FPS, args.image_size)
            write_s += time.perf_counter() - t0
            write_frames += sum(r.num_frames for r in records)

    n = len(episodes)
    per_frame_render, per_frame_write = render_s / render_frames, write_s / write_frames
    print(f"image size {args.image_size}, {args.demos} demos + {args.rollouts} rollouts")
    demo_len, rollout_len = np.mean(frames["demo"]), np.mean(frames["rollout"])
    print(f"mean frames per episode: demo {demo_len:.1f}, rollout {rollout_len:.1f}")
    print(f"shader warm-up + env creation: {warmup:.1f} s (once per process)")
    for name, per_frame in (
        ("simulate", physics / total_frames),
        ("render", per_frame_render),
        ("write", per_frame_write),
    ):
        per_episode = per_frame * total_frames / n
        print(f"{name + ':':9s} {per_episode:.2f} s/episode ({per_frame * 1e3:.1f} ms/frame)")
    projected = warmup + physics + (per_frame_render + per_frame_write) * total_frames
    print(f"projected full build: {projected:.0f} s ({projected / 60:.1f} min) for {total_frames} frames")


if __name__ == "__main__":
    main()
