"""``python -m ars.curation progress=IN.parquet horizon=H rule=zero|stage|random_keep|none ... out=OUT``

Reads a progress table (see :mod:`ars.data.progress_table`), applies the rule, writes the selection table
(``episode_index, frame_index, progress, delta, kept, source``) to ``out`` and its summary to
``<out without .parquet>.summary.json``. Demo rows (``source == "demo"``) are always kept. The stage rule
takes ``bins=``, ``alpha=``, ``require_positive=``; random_keep takes ``random_ratio=`` and ``random_seed=``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import ArsError
from ars.curation.rule_config import RULES, RuleConfig
from ars.curation.rules import select
from ars.data import progress_table
from ars.data.curve import CurveError

SPEC = {
    "progress": Arg(str, help="input progress parquet"),
    "out": Arg(str, help="output selection parquet"),
    "horizon": Arg(int, help="chunk horizon H in frames"),
    # success_only needs outcome labels, which a progress table does not carry: use train.py for it.
    "rule": Arg(str, "zero", "selection rule", choices=tuple(r for r in RULES if r != "success_only")),
    "bins": Arg(int, 8, "stage rule: number of progress bins B"),
    "alpha": Arg(float, 0.3, "stage rule: fraction kept per bin"),
    "require_positive": Arg(bool, False, "stage rule: also require delta > 0"),
    "include_tail": Arg(bool, False, "also use starts whose t+H passes the last frame"),
    "random_ratio": Arg(
        str, "zero", "random_keep rule: 'zero' (the zero rule's retained ratio) or a number in (0, 1]"
    ),
    "random_seed": Arg(int, 0, "random_keep rule: seed of the random subset (>= 0)"),
    "scale": Arg(int, 0, "points scale when the file has 'points' but no metadata (0 = from the file)"),
}
USAGE = (
    "python -m ars.curation progress=IN.parquet horizon=H rule=zero|stage|random_keep|none "
    "[bins=B alpha=A] [random_ratio=zero|R random_seed=S] out=OUT.parquet"
)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    a = parse_or_exit(argv, SPEC, USAGE)
    try:
        rule = RuleConfig(
            name=a["rule"],
            horizon=a["horizon"],
            bins=a["bins"],
            alpha=a["alpha"],
            require_positive=a["require_positive"],
            include_tail=a["include_tail"],
            random_ratio=a["random_ratio"],  # a numeric string is read as the number
            random_seed=a["random_seed"],
        )
        try:
            df, scale = progress_table.read(Path(a["progress"]))
        except CurveError:
            if not a["scale"]:
                raise
            import pandas as pd

            df, scale = pd.read_parquet(a["progress"]), a["scale"]
        if a["scale"]:
            scale = a["scale"]
        sel = select(progress_table.to_curves(df, scale), rule)
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = Path(a["out"])
    atomic.write_parquet(out, sel.table)
    summary_path = out.with_name(out.name.removesuffix(".parquet") + ".summary.json")
    atomic.write_json(summary_path, sel.summary)
    for w in sel.summary["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print(json.dumps({k: sel.summary[k] for k in ("rule", "retained_ratio", "rollout_candidates")}))
    print(f"wrote {out} and {summary_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
