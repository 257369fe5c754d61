"""``python -m real_robot summary db=PATH [out=DIR] [configs=A,B]``: success rates, intervals, tests.

Prints the table in the layout of `tab:realrobot` and writes ``summary.json`` (per configuration ``n``,
``successes``, ``rate``, ``ci_low``, ``ci_high`` and ``pairwise`` p-values; rates are fractions 0..1)
with ``summary.csv``, ``summary.parquet``, ``summary.tex`` and ``summary.png`` beside it, in ``out``
(default: the SQLite file's folder).
"""

from __future__ import annotations

import sys

from ars.common.cli_args import Arg, parse_or_exit
from real_robot.commands.common import DB_ARG, StoreError, fail, open_store, output_dir
from real_robot.report import groups, write_summary
from real_robot.summary import summarize, text_table
from real_robot.trial_queue import PlanQueue

SPEC = {
    "db": DB_ARG,
    "out": Arg(str, "", "output folder (default: the folder of the SQLite file)"),
    "configs": Arg(str, "", "comma-separated configurations to compare (default: all)"),
    "plot": Arg(bool, True, "also write summary.png"),
}
USAGE = "python -m real_robot summary db=PATH [out=DIR] [configs=A,B]"


def main(argv: list[str]) -> int:
    a = parse_or_exit(argv, SPEC, USAGE)
    names = [c.strip() for c in a["configs"].split(",") if c.strip()] or None
    try:
        with open_store(a["db"]) as store:
            summary = summarize(groups(store, names))
            where = store.where
            for p in store.plans():
                done, total = PlanQueue(store, p).progress()
                if p.blind and done < total:
                    print(
                        f"warning: plan {p.name} is blind and unfinished ({done} of {total}); keep these "
                        "results away from the operator until it ends",
                        file=sys.stderr,
                    )
    except StoreError as e:
        return fail(str(e))
    if not summary.configs:
        return fail(f"db={a['db']}: no sessions to summarise")
    print(text_table(summary))
    paths = write_summary(summary, output_dir(a["db"], a["out"]), where, plot=a["plot"])
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
