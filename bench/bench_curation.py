"""Benchmark: curation rules at the paper's LIBERO-Long scale (4,096 trajectories, ~390 frames each).

Prints, per rule, the seconds select() takes on synthetic monotone-with-noise curves in ARS points (best
of ``repeats`` runs, median beside it) and whether that meets the target: under 1 s on a 2-core machine
for about 1.56 M candidates (the stage rule's target; zero and none must stay at least as fast). Run:
make bench, or .venv/bin/python bench/bench_curation.py [episodes] [frames] [repeats]
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from ars.curation.rule_config import RuleConfig
from ars.curation.rules import select
from ars.data.curve import Curve

TARGET_S = 1.0  # seconds per select() call at the default size
RULES = (RuleConfig("zero", 10), RuleConfig("stage", 10, 8, 0.3), RuleConfig("none", 10))


def synthetic(n_episodes: int, n_frames: int, seed: int = 0) -> list[Curve]:
    """Rollout curves in points out of 1000: steps of 0, 1, 2 or 5 points, a 20-point drop at ~3 % of
    frames, clipped to [0, 1000]; outcomes drawn with P(success) = 0.54."""
    rng = np.random.default_rng(seed)
    curves = []
    for ep in range(n_episodes):
        steps = rng.choice([0, 0, 0, 1, 2, 5], size=n_frames - 1)
        steps[rng.random(n_frames - 1) < 0.03] = -20
        pts = np.clip(np.concatenate([[0], np.cumsum(steps)]), 0, 1000).astype(np.int64)
        curves.append(Curve(ep, pts / 1000.0, pts, 1000, "rollout", bool(rng.random() < 0.54)))
    return curves


def timed(curves: list[Curve], rule: RuleConfig, repeats: int) -> tuple[list[float], dict]:
    """Seconds of each of ``repeats`` select() calls, and the last call's summary."""
    seconds = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sel = select(curves, rule)
        seconds.append(time.perf_counter() - t0)
    return seconds, sel.summary


def main() -> None:
    n_ep = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
    n_fr = int(sys.argv[2]) if len(sys.argv) > 2 else 390
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    t0 = time.perf_counter()
    curves = synthetic(n_ep, n_fr)
    print(f"made {n_ep} curves x {n_fr} frames in {time.perf_counter() - t0:.2f} s")
    for rule in RULES:
        seconds, summary = timed(curves, rule, repeats)
        best, median, n = min(seconds), statistics.median(seconds), summary["rollout_candidates"]
        verdict = "PASS" if best < TARGET_S else "FAIL"
        print(
            f"rule={rule.name:5s} {n:,} candidates in {best:.2f} s (median {median:.2f} s of {repeats}; "
            f"target < {TARGET_S:g} s: {verdict}), {n / best / 1e6:.1f} M/s, "
            f"retained {summary['retained_ratio']:.3f}"
        )


if __name__ == "__main__":
    main()
