"""A separate writer process for the concurrency and SIGKILL tests.

python writer_proc.py concurrent DB NAME GO_FILE   # waits for GO_FILE, writes, prints a JSON tally
python writer_proc.py steady DB CONFIG N           # logs trials in order, printing "committed I" after each
"""

from __future__ import annotations

import json
import sys
import time
from collections import Counter
from pathlib import Path

from real_robot.records import TrialRecord
from real_robot.store import TrialConflict, TrialStore

OWN, SHARED_SAME, SHARED_RACE = 500, 150, 50  # per writer: 500 own trials, 200 contended


def concurrent(db: str, name: str, go: str) -> None:
    store = TrialStore.open(db, create=False)
    print("ready", flush=True)
    while not Path(go).exists():
        time.sleep(0.01)
    tally: Counter[str] = Counter()
    for i in range(OWN):
        # Interleave own trials with shared ones so the two processes contend on the same rows.
        tally["own_" + store.log_trial(TrialRecord(f"own_{name}", i, "success", "op")).status] += 1
        if i < SHARED_SAME:  # both processes write the identical record: one inserts, one is a no-op
            rec = TrialRecord("shared", i, "failure", "op", reason="same verdict")
            tally["same_" + store.log_trial(rec).status] += 1
        elif i < SHARED_SAME + SHARED_RACE:  # different records for one trial: one wins, one is refused
            rec = TrialRecord("shared", i, "success", "op", note=f"from {name}")
            try:
                tally["race_" + store.log_trial(rec).status] += 1
            except TrialConflict:
                tally["race_conflict"] += 1
    print(json.dumps(dict(tally)), flush=True)


def steady(db: str, config: str, n: int) -> None:
    store = TrialStore.open(db, create=False)
    start = store.next_trial(config) or 0
    for i in range(start, n):
        store.log_trial(TrialRecord(config, i, "success" if i % 3 else "failure", "op", note="x" * 200))
        print(f"committed {i}", flush=True)


if __name__ == "__main__":
    mode, *args = sys.argv[1:]
    if mode == "concurrent":
        concurrent(*args)
    else:
        steady(args[0], args[1], int(args[2]))
