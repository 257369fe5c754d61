"""``python -m real_robot export db=PATH out=trials.csv|trials.parquet [history=true]``

One row per trial (its current record), or every revision with ``history=true`` (the audit trail, with a
``current`` column). Telemetry is flattened to ``screw<i>_rotation_s`` and ``screw<i>_peak_torque_nm``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from real_robot.commands.common import DB_ARG, StoreError, fail, open_store
from real_robot.report import trials_frame

SPEC = {
    "db": DB_ARG,
    "out": Arg(str, help="output file ending in .csv or .parquet"),
    "history": Arg(bool, False, "every revision instead of the current record of each trial"),
}
USAGE = "python -m real_robot export db=PATH out=trials.csv|trials.parquet [history=true]"


def main(argv: list[str]) -> int:
    a = parse_or_exit(argv, SPEC, USAGE)
    out = Path(a["out"])
    if out.suffix not in (".csv", ".parquet"):
        return fail(f"out={a['out']}: end the name in .csv or .parquet")
    try:
        with open_store(a["db"]) as store:
            df = trials_frame(store, history=a["history"])
    except StoreError as e:
        return fail(str(e))
    if out.suffix == ".csv":
        atomic.write_text(out, df.to_csv(index=False))
    else:
        atomic.write_parquet(out, df, metadata={"times": "ISO-8601 UTC", "durations": "seconds"})
    print(f"wrote {len(df)} rows to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
