"""How busy a grid kept its cores, from its jobs' start and end times (``job_timing.json``, one per job).

Idle core time is ``cores x wall - sum(job durations)``: the core-seconds no job ran in, within the grid's
wall-clock span (the launch of the sweep to its return, so start-up and the last job's tail count as idle).
Pure logic plus one reader; ``sim_eval.benchmark`` writes the result into ``<out>/timing.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

JOB_TIMING = "job_timing.json"  # what each train.py job writes in its run folder (sim_eval.pipeline)


def read_jobs(runs: Path, since: float) -> list[dict]:
    """The job timings under ``runs`` (``<method>/seed_<s>/job_timing.json``) of jobs started at or after
    ``since`` (epoch seconds), sorted by start; each with its ``job`` folder name."""
    jobs = []
    for f in sorted(Path(runs).glob(f"*/*/{JOB_TIMING}")):
        t = json.loads(f.read_text())
        if t["start"] >= since:
            jobs.append({"job": f"{f.parent.parent.name}/{f.parent.name}", **t})
    return sorted(jobs, key=lambda j: j["start"])


def idle_share(jobs: list[dict], start: float, end: float, cores: int) -> dict:
    """Busy and idle core-seconds of ``jobs`` within [start, end] on ``cores`` cores (seconds and shares)."""
    if cores < 1:
        raise ValueError(f"cores must be >= 1, got {cores}")
    wall = max(end - start, 0.0)
    busy = sum(max(min(j["end"], end) - max(j["start"], start), 0.0) for j in jobs)
    capacity = cores * wall
    idle = max(capacity - busy, 0.0)
    return {
        "cores": cores,
        "jobs": len(jobs),
        "wall_s": round(wall, 2),
        "busy_core_s": round(busy, 2),
        "idle_core_s": round(idle, 2),
        "idle_share": round(idle / capacity, 4) if capacity else None,
        "most_at_once": max_concurrent(jobs),
    }


def max_concurrent(jobs: list[dict]) -> int:
    """The most jobs that ran at the same moment."""
    events = sorted(
        [(j["start"], 1) for j in jobs] + [(j["end"], -1) for j in jobs], key=lambda e: (e[0], e[1])
    )
    now = best = 0
    for _, d in events:
        now += d
        best = max(best, now)
    return best
