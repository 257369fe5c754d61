"""``python -m ars.review.export run=<run dir> out=<file.parquet> [db=<run>/review.db]``: the curves in
force after review, as a candidate table for ``curation=ars_audit`` (``candidate_file=``).

One row per frame of every scored episode that is not excluded: ``dataset, dataset_episode_index,
episode_index, frame_index, progress`` (floats 0..1, the corrected curve where a reviewer corrected it,
else the scorer's). ARS caches each audited episode under the digest of its own candidate curve, so
re-exporting after a new correction and auditing again rescores the corrected episodes only.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common.cli_args import Arg, parse
from ars.common.errors import ArsError

SPEC = {
    "run": Arg(str, help="a curated run directory"),
    "out": Arg(str, help="the candidate table to write (.parquet)"),
    "db": Arg(str, "", "the review store; default <run>/review.db"),
}


def reviewed_curves(data, store) -> object:
    """The table (a pandas DataFrame) of the curves in force, see the module docstring."""
    import pandas as pd

    from ars.curation.corrections import SCALE, curve_in_force

    decided = store.current()
    rows = []
    for v in sorted(data.episodes.values(), key=lambda v: v.index):
        _, pts = curve_in_force(decided.get((v.dataset, v.local_index)), v.fingerprint, v.points)
        if pts is not None:
            rows += [(v.dataset, v.local_index, v.index, f, int(p) / SCALE) for f, p in enumerate(pts)]
    cols = ["dataset", "dataset_episode_index", "episode_index", "frame_index", "progress"]
    return pd.DataFrame(rows, columns=cols)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    from ars.common import atomic
    from ars.review.__main__ import open_review

    try:
        a = parse(argv, SPEC)
        data, store = open_review(Path(a["run"]), a["db"])
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    table = reviewed_curves(data, store)
    out = atomic.write_parquet(Path(a["out"]), table)
    n = table["episode_index"].nunique() if len(table) else 0
    print(f"export: {n} episodes' curves (review store revision {store.revision()}) -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
