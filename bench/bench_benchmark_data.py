"""Benchmark of the curation benchmark's data generation: episodes/s without and with rendering, side by side.

    .venv/bin/python bench/bench_benchmark_data.py [--episodes 12] [--image-size 64]

Simulates the same behaviour episodes (the benchmark's mix, the same seeds) twice in one process: state only
(what `python -m sim_eval.datagen.benchmark_data` does by default) and with the camera rendered at every
frame (its optional `render=true` pass), then projects the default 300 + 300 episodes both ways. Target
(issue 12): the whole benchmark in 60 minutes on 2 cores, so generation must stay a few minutes.
"""

from __future__ import annotations

import argparse
import logging
import time

from sim_eval.datagen.benchmark_data import episode_seed, plan_for
from sim_eval.maniskill.rollout import simulate_plan
from sim_eval.maniskill.scene import make_env


def run(env, kinds: list[tuple[str, int]], render: bool) -> tuple[float, int]:
    t0 = time.perf_counter()
    frames = 0
    for kind, i in kinds:
        s = episode_seed(0, kind, i)
        make_plan, label = plan_for(kind, s)
        record, _ = simulate_plan(
            env, "rollout" if kind == "rollout" else "demo", s, make_plan, label, render
        )
        frames += record.num_frames
    return time.perf_counter() - t0, frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument("--image-size", type=int, default=64)
    args = parser.parse_args()
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
    env = make_env(args.image_size)
    kinds = [("rollout", i) for i in range(args.episodes // 2)] + [
        ("expert", i) for i in range(args.episodes // 2)
    ]
    run(env, kinds[:1], render=True)  # shader warm-up, not counted
    plain, frames = run(env, kinds, render=False)
    rendered, _ = run(env, kinds, render=True)
    env.close()
    n = len(kinds)
    print(f"{n} episodes ({frames} frames), camera {args.image_size}px, 2 cores:")
    print(f"  state only : {n / plain:6.2f} episodes/s  ({frames / plain:6.0f} frames/s)")
    print(f"  rendered   : {n / rendered:6.2f} episodes/s  ({frames / rendered:6.0f} frames/s)")
    print(
        f"  rendering costs {rendered / plain:.1f}x; default 600 episodes: {600 / (n / plain) / 60:.1f} min "
        f"state only vs {600 / (n / rendered) / 60:.1f} min rendered (target: minutes of a 60-min grid)"
    )
    print("  reproduce: .venv/bin/python bench/bench_benchmark_data.py")


if __name__ == "__main__":
    main()
