"""Benchmark: trial-store write throughput on SQLite (WAL, synchronous=FULL, one commit per trial).

Prints trials/s for one writer, for two writer processes on one file, and the time to read every current
record and summarise. A cell logs one trial every minute or so; this shows the headroom. Run: make bench,
or .venv/bin/python bench/bench_real_robot_store.py [trials]
"""

from __future__ import annotations

import multiprocessing as mp
import sys
import tempfile
import time
from pathlib import Path

from real_robot.records import SessionSpec, TrialRecord
from real_robot.report import groups
from real_robot.store import TrialStore
from real_robot.summary import summarize

TELEMETRY = {
    "screws": [{"screw": i, "rotation_s": 2.5, "peak_torque_nm": 1.8} for i in range(3)],
    "timeout": None,
}


def _write(db: str, config: str, n: int) -> None:
    with TrialStore.open(db, create=False) as st:
        for i in range(n):
            st.log_trial(
                TrialRecord(config, i, "success" if i % 5 else "failure", "bench", telemetry=TELEMETRY)
            )


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 500
    with tempfile.TemporaryDirectory() as d:
        db = str(Path(d) / "bench.db")
        with TrialStore.open(db) as st:
            for c in ("one", "two_a", "two_b"):
                st.create_session(SessionSpec(c, "ckpt", 0, planned_trials=n))
        t0 = time.perf_counter()
        _write(db, "one", n)
        dt = time.perf_counter() - t0
        print(f"1 writer : {n} trials in {dt:.2f} s = {n / dt:.0f} trials/s")
        ctx = mp.get_context("spawn")
        procs = [ctx.Process(target=_write, args=(db, c, n)) for c in ("two_a", "two_b")]
        t0 = time.perf_counter()
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        dt = time.perf_counter() - t0
        print(f"2 writers: {2 * n} trials in {dt:.2f} s = {2 * n / dt:.0f} trials/s (incl. process start)")
        with TrialStore.open(db, create=False) as st:
            t0 = time.perf_counter()
            s = summarize(groups(st))
            dt = time.perf_counter() - t0
        print(f"summary of {sum(c.n for c in s.configs)} trials in {dt * 1000:.0f} ms")


if __name__ == "__main__":
    main()
