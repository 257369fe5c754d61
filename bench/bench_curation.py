"""Benchmark: curation rules at the paper's LIBERO-Long scale (4,096 trajectories, ~390 frames each).

Prints seconds per rule on synthetic monotone-with-noise curves in ARS points. Run: make bench, or
.venv/bin/python bench/bench_curation.py [episodes] [frames]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ars.curation.rule_config import RuleConfig
from ars.curation.rules import select
from ars.data.curve import Curve


def synthetic(n_episodes: int, n_frames: int, seed: int = 0) -> list[Curve]:
    rng = np.random.default_rng(seed)
    curves = []
    for ep in range(n_episodes):
        steps = rng.choice([0, 0, 0, 1, 2, 5], size=n_frames - 1)
        steps[rng.random(n_frames - 1) < 0.03] = -20
        pts = np.clip(np.concatenate([[0], np.cumsum(steps)]), 0, 1000).astype(np.int64)
        curves.append(Curve(ep, pts / 1000.0, pts, 1000, "rollout", bool(rng.random() < 0.54)))
    return curves


def main() -> None:
    n_ep = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
    n_fr = int(sys.argv[2]) if len(sys.argv) > 2 else 390
    t0 = time.perf_counter()
    curves = synthetic(n_ep, n_fr)
    print(f"made {n_ep} curves x {n_fr} frames in {time.perf_counter() - t0:.2f} s")
    for rule in (RuleConfig("zero", 10), RuleConfig("stage", 10, 8, 0.3), RuleConfig("none", 10)):
        t0 = time.perf_counter()
        sel = select(curves, rule)
        dt = time.perf_counter() - t0
        n = sel.summary["rollout_candidates"]
        print(
            f"rule={rule.name:6s} {n:,} candidates in {dt:.2f} s ({n / dt / 1e6:.2f} M/s), "
            f"retained {sel.summary['retained_ratio']:.3f}"
        )


if __name__ == "__main__":
    main()
