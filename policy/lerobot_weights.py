"""Export a curation as per-frame parquet files in the layout LeRobot's sample weighting reads.

For users who train with stock ``lerobot-train``: one file per dataset with LeRobot's RA-BC columns
``index`` (the dataset's global frame index), ``episode_index`` (the dataset's own), ``frame_index`` and
``progress_sparse`` (our dense progress, 0..1, NaN where the episode was not scored), plus ``weight``
(our binary selection: 1.0 kept chunk start, 0.0 dropped, NaN where no chunk starts) and ``source``.

    lerobot-train --dataset.root=ROOT --sample_weighting.type=rabc \\
        --sample_weighting.progress_path=FILE --sample_weighting.kappa=1e-6 ...

Note what that does: RA-BC recomputes Δ = p[t+chunk_size] − p[t] from ``progress_sparse`` and weights
Δ > κ by 1, Δ < 0 by 0 and 0 ≤ Δ ≤ κ softly. With κ → 0 and chunk_size = H this approximates the zero
rule; it does not reproduce the stage rule or the demo/rollout ratio. The exact binary selection is the
``weight`` column, which ARS-Learn's own trainer uses.

    python -m policy.lerobot_weights run=RUN_DIR [out=DIR]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import MissingInput
from ars.data.curve import densify


def weights_table(
    selection: pd.DataFrame, progress: pd.DataFrame, episodes: dict[int, tuple[int, int]]
) -> pd.DataFrame:
    """Per-frame rows of one dataset (pure).

    Args:
        selection: that dataset's selection rows (``dataset_episode_index, frame_index, kept, source``).
        progress: that dataset's native progress rows (``dataset_episode_index, frame_index, progress``).
        episodes: local episode index -> (first global frame index, number of frames).
    """
    parts = []
    sel_by_ep = dict(tuple(selection.groupby("dataset_episode_index")))
    prog_by_ep = dict(tuple(progress.groupby("dataset_episode_index"))) if len(progress) else {}
    for ep, (start, n) in sorted(episodes.items()):
        frames = np.arange(n, dtype=np.int64)
        p = np.full(n, np.nan)
        if ep in prog_by_ep:
            g = prog_by_ep[ep].sort_values("frame_index")
            p = densify(g["frame_index"].to_numpy(), g["progress"].to_numpy(dtype=np.float64), n - 1)
        w = np.full(n, np.nan)
        source = ""
        if ep in sel_by_ep:
            s = sel_by_ep[ep]
            w[s["frame_index"].to_numpy(dtype=np.int64)] = s["kept"].to_numpy(dtype=np.float64)
            source = str(s["source"].iloc[0])
        parts.append(
            pd.DataFrame(
                {
                    "index": start + frames,
                    "episode_index": ep,
                    "frame_index": frames,
                    "progress_sparse": p,
                    "weight": w,
                    "source": source,
                }
            )
        )
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def export(run_dir: Path, out: Path | None = None) -> list[Path]:
    """Write ``<out>/<dataset>_sarm_progress.parquet`` for each dataset of a curate run."""
    run_dir = Path(run_dir)
    report = run_dir / "report.json"
    selection_path = run_dir / "curate" / "selection.parquet"
    if not report.is_file() or not selection_path.is_file():
        raise MissingInput(f"{run_dir} is not a curate run directory (report.json, curate/selection.parquet)")
    cfg = json.loads(report.read_text())["config"]
    return export_datasets(run_dir, cfg["dataset"]["datasets"], out)


def export_datasets(run_dir: Path, datasets: list[dict], out: Path | None = None) -> list[Path]:
    """The export of the curate stage under ``run_dir`` for ``datasets`` (``name``, ``repo_id``, ``root``
    each), written to ``out`` (default ``<run_dir>/curate/lerobot_weights``); ``train.py`` calls it right
    after the curate stage when ``curation.export_rabc`` is set."""
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

    run_dir = Path(run_dir)
    selection = pd.read_parquet(run_dir / "curate" / "selection.parquet")
    prog_path = run_dir / "curate" / "progress.parquet"
    progress = pd.read_parquet(prog_path) if prog_path.is_file() else pd.DataFrame(columns=["dataset"])
    out = Path(out) if out else run_dir / "curate" / "lerobot_weights"
    written = []
    for d in datasets:
        meta = LeRobotDatasetMetadata(d["repo_id"], root=d["root"])
        episodes = {
            int(e["episode_index"]): (int(e["dataset_from_index"]), int(e["length"])) for e in meta.episodes
        }
        table = weights_table(
            selection[selection["dataset"] == d["name"]], progress[progress["dataset"] == d["name"]], episodes
        )
        written.append(atomic.write_parquet(out / f"{d['name']}_sarm_progress.parquet", table))
    return written


SPEC = {"run": Arg(str, help="a run directory with a curate stage"), "out": Arg(str, "", "output folder")}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    a = parse_or_exit(argv, SPEC, "python -m policy.lerobot_weights run=RUN_DIR [out=DIR]")
    try:
        paths = export(Path(a["run"]), Path(a["out"]) if a["out"] else None)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for p in paths:
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
