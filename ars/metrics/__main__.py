"""``python -m ars.metrics predictions=FILE.parquet out=DIR``

Reads a semantic-mismatch predictions file (columns in :mod:`ars.metrics.table`), computes VOC, FPSR,
EPCR, CMPG and the tolerance table, writes ``DIR/metrics.json`` and prints a short table. Input
mistakes exit 2 with one line naming the problem.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.metrics import table
from ars.metrics.report import evaluate, format_table
from ars.metrics.series import MetricsInputError

SPEC = {
    "predictions": Arg(str, help="parquet: pair_id, instruction (correct|mismatch), frame_index, progress"),
    "out": Arg(str, help="output folder; metrics.json is written there"),
}
USAGE = "python -m ars.metrics predictions=FILE.parquet out=DIR"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    a = parse_or_exit(argv, SPEC, USAGE)
    try:
        metrics = evaluate(table.load(Path(a["predictions"])))
    except MetricsInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    metrics = {**metrics, "predictions": str(a["predictions"])}
    path = atomic.write_json(Path(a["out"]) / "metrics.json", metrics)
    print(format_table(metrics))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
