"""Benchmark: trial-store write throughput on SQLite and on PostgreSQL, side by side, one commit per trial.

SQLite: one file in WAL mode with ``synchronous=FULL``; PostgreSQL: a throwaway local server from Debian's
binaries (``tests/pg_server.py``: ``initdb`` in a temporary folder, fsync on, loopback TCP).
Prints trials/s for one writer and for two writer processes at once (timed from a common start signal,
so process start-up is left out), and the time to read every current record and summarise: the first
read right after the writers, then the median of three more (each on a new opening of the store). A cell logs
one trial every minute or so; this shows the headroom. Run: make bench, or

    .venv/bin/python bench/bench_real_robot_store.py [trials per writer, default 500]
"""

from __future__ import annotations

import multiprocessing as mp
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.append(str(ROOT / "tests"))  # pg_server: the tests' throwaway PostgreSQL

from real_robot.records import SessionSpec, TrialRecord  # noqa: E402
from real_robot.report import groups  # noqa: E402
from real_robot.store import TrialStore  # noqa: E402
from real_robot.summary import summarize  # noqa: E402

TELEMETRY = {
    "screws": [{"screw": i, "rotation_s": 2.5, "peak_torque_nm": 1.8} for i in range(3)],
    "timeout": None,
}


def _write(db: str, config: str, n: int, go, out) -> None:
    with TrialStore.open(db, create=False) as st:
        st.next_trial(config)  # connected and warm before the start signal
        go.wait()
        t0 = time.perf_counter()
        for i in range(n):
            st.log_trial(
                TrialRecord(config, i, "success" if i % 5 else "failure", "bench", telemetry=TELEMETRY)
            )
        out.put(time.perf_counter() - t0)


def run(db: str, n: int) -> dict[str, float]:
    with TrialStore.open(db) as st:
        for c in ("one", "two_a", "two_b"):
            st.create_session(SessionSpec(c, "ckpt", 0, planned_trials=n))
    ctx = mp.get_context("spawn")
    res = {}
    for label, configs in (("1 writer", ["one"]), ("2 writers", ["two_a", "two_b"])):
        go, out = ctx.Event(), ctx.Queue()
        procs = [ctx.Process(target=_write, args=(db, c, n, go, out)) for c in configs]
        for p in procs:
            p.start()
        time.sleep(3.0)  # every writer connected
        go.set()
        seconds = max(out.get(timeout=600) for _ in procs)
        for p in procs:
            p.join()
        res[label] = len(configs) * n / seconds
    reads = []
    for _ in range(4):  # the first read right after the writers, then three more, each on a new opening
        with TrialStore.open(db, create=False) as st:
            t0 = time.perf_counter()
            s = summarize(groups(st))
            reads.append((time.perf_counter() - t0) * 1000)
    res["summary_ms"], res["summary_again_ms"] = reads[0], statistics.median(reads[1:])
    res["trials"] = sum(c.n for c in s.configs)
    return res


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 500
    import pg_server

    rows = {}
    with tempfile.TemporaryDirectory() as d:
        rows["SQLite (WAL, synchronous=FULL)"] = run(str(Path(d) / "bench.db"), n)
    why = pg_server.problem()
    if why is None:
        server = pg_server.PgServer()
        try:
            rows["PostgreSQL 15 (local, fsync on)"] = run(server.new_database(), n)
        finally:
            server.stop()
    print(f"\ntrial store, {n} trials per writer, one transaction per trial (2 cores)")
    print(f"{'backend':34s} {'1 writer':>12s} {'2 writers':>12s} {'summary: first':>15s} {'then':>8s}")
    for name, r in rows.items():
        print(
            f"{name:34s} {r['1 writer']:8.0f} t/s {r['2 writers']:8.0f} t/s "
            f"{r['summary_ms']:12.0f} ms {r['summary_again_ms']:5.0f} ms  ({r['trials']} trials)"
        )
    if why is not None:
        print(f"PostgreSQL: skipped, {why}")


if __name__ == "__main__":
    main()
