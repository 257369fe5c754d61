"""Score the semantic-mismatch benchmark with any scorer and report reward quality.

    python -m sim_eval.mismatch scorer=ars vlm=qwen36_27b_vllm [data=data/mismatch] [out=outputs/mismatch]
        [label=NAME] [size=N] [other Hydra overrides, e.g. curation.concurrency=32]

``scorer`` names a curation preset (``configs/curation/``: ars, privileged, ...), whose scorer and params
are used, with the VLM of ``vlm=``. Every sample (both instructions of each pair) is scored through the
batch machinery of the curate stage (score cache one file per sample, resumable, concurrent, leased).
Writes ``out/<label>/predictions.parquet`` (native predictions only: ``pair_id, instruction, frame_index,
progress`` and ``points``/``scale`` for integer scorers), ``out/<label>/metrics.json``
(``python -m ars.metrics``), ``out/<label>/curves.png``, and ``out/table.md``/``table.csv`` with every
scorer evaluated into ``out`` so far, in the layout of `tab:mismatch-main`. TOPReward is reported in
both output conventions (``<label>`` and ``<label>-prob`` or ``-linear``, `app:cmpg`). Pairs with a failed
sample are left out of the metrics and counted.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ars.common import atomic
from ars.common.cli_args import split_own
from ars.common.errors import ArsError

OWN_KEYS = ("scorer", "data", "out", "label", "size")
USAGE = "python -m sim_eval.mismatch scorer=PRESET [vlm=...] [data=DIR] [out=DIR] [label=NAME] [size=N]"


def split_args(argv: list[str]) -> tuple[dict[str, str], list[str]]:
    """This CLI's own keys (``OWN_KEYS``) and the Hydra overrides."""
    return split_own(argv, OWN_KEYS)


def prediction_rows(pair_id: int, which: str, score: Any, n_frames: int) -> list[dict]:
    """One row per native prediction of a sample's score."""
    rows = []
    for i, (f, p) in enumerate(zip(score.frames, score.progress, strict=True)):
        rows.append(
            {
                "pair_id": pair_id,
                "instruction": which,
                "frame_index": int(f),
                "progress": float(p),
                "points": None if score.points is None else int(score.points[i]),
                "scale": None if score.scale is None else int(score.scale),
                "n_frames": n_frames,
            }
        )
    return rows


def predictions_frame(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    for col in ("points", "scale"):
        df[col] = df[col].astype("Int64")
    return df


def table(out: Path) -> tuple[str, pd.DataFrame]:
    """Every ``out/<label>/metrics.json`` side by side (`tab:mismatch-main` columns, plus EPCR)."""
    rows = []
    for f in sorted(Path(out).glob("*/metrics.json")):
        m = json.loads(f.read_text())
        rows.append(
            {
                "method": f.parent.name,
                "voc": m["voc"],
                "fpsr": m["fpsr"],
                "cmpg": m["cmpg"],
                "epcr": m["epcr"],
                "pairs": m["n_pairs"],
                "scorer": m.get("scorer", ""),
            }
        )
    df = pd.DataFrame(rows, columns=["method", "voc", "fpsr", "cmpg", "epcr", "pairs", "scorer"])
    lines = ["| Method | VOC ↑ | FPSR ↑ | CMPG ↑ | EPCR | pairs |", "|---|---|---|---|---|---|"]
    for r in df.itertuples():
        lines.append(f"| {r.method} | {r.voc:.3f} | {r.fpsr:.3f} | {r.cmpg:.3f} | {r.epcr:.3f} | {r.pairs} |")
    return "\n".join(lines), df


def plot_curves(pred: pd.DataFrame, path: Path, title: str) -> Path:
    """Mean progress over normalised time under correct and mismatch instructions, with a few samples
    (linear interpolation between native predictions, for the picture only)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = np.linspace(0, 1, 51)
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for which, colour in (("correct", "tab:green"), ("mismatch", "tab:red")):
        curves = []
        for _, g in pred[pred.instruction == which].groupby("pair_id"):
            t = g.frame_index.to_numpy() / max(int(g.frame_index.max()), 1)
            curves.append(np.interp(grid, t, g.progress.to_numpy()))
        if not curves:
            continue
        for c in curves[:8]:
            ax.plot(grid, c, color=colour, alpha=0.15, lw=0.8)
        ax.plot(grid, np.mean(curves, axis=0), color=colour, lw=2, label=f"{which} (mean of {len(curves)})")
    ax.set_xlabel("normalised time")
    ax.set_ylabel("progress")
    ax.set_ylim(-0.03, 1.03)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out = atomic.write_bytes_with(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return out


def run(cfg: Any, data: Path, out: Path, label: str, size: int | None) -> dict:
    from ars.metrics import table as metrics_table
    from ars.metrics.report import evaluate
    from ars.scorers import make_scorer
    from ars.scoring.executor import score_configured
    from ars.scoring.run_config import scorer_params
    from ars.scoring.score_cache import ScoreCache
    from sim_eval.mismatch.samples import Benchmark

    bench = Benchmark(data)
    samples = bench.samples(size)
    by_key = {s.key: s for s in samples}
    trajs = {s.key: bench.open(s) for s in samples}
    c = cfg.curation
    scorer = make_scorer(c.scorer.name, **scorer_params(cfg))
    cache = ScoreCache.of(Path(cfg.paths.cache_dir), scorer, benchmark=str(data.resolve()))
    scores = score_configured(cfg, list(by_key), trajs.__getitem__, scorer, cache)
    failed = sorted({s.pair_id for k, s in by_key.items() if scores[k].status != "ok"})
    ok_pairs = {s.pair_id for s in samples} - set(failed)
    if not ok_pairs:
        raise ValueError(f"every pair has a failed sample ({len(failed)}); see the score cache {cache.dir}")
    ok = {k: s for k, s in by_key.items() if s.pair_id in ok_pairs}
    facts = dict(
        scorer=c.scorer.name,
        preset=c.name,
        provenance=scorer.provenance(),
        failed_pairs=failed,
        benchmark=str(data),
    )
    views = {label: {k: scores[k] for k in ok}}
    # TOPReward keeps both output conventions (`app:cmpg`): the other one is reported beside it.
    extras = [scores[k].extra or {} for k in ok]
    if all("progress_linear" in e and "progress_prob" in e for e in extras):
        other = "prob" if extras[0].get("normalization") == "linear" else "linear"
        views[f"{label}-{other}"] = {
            k: dataclasses.replace(scores[k], progress=list(scores[k].extra[f"progress_{other}"])) for k in ok
        }
    written = {}
    for name, view in views.items():
        rows = [
            r
            for k, s in ok.items()
            for r in prediction_rows(s.pair_id, s.instruction, view[k], trajs[k].n_frames)
        ]
        dest = Path(out) / name
        pred_path = atomic.write_parquet(dest / "predictions.parquet", predictions_frame(rows))
        m = {**evaluate(metrics_table.load(pred_path)), **facts, "predictions": str(pred_path)}
        atomic.write_json(dest / "metrics.json", m)
        plot_curves(pd.read_parquet(pred_path), dest / "curves.png", f"{name} on {len(ok_pairs)} pairs")
        written[name] = m
    md, df = table(out)
    atomic.write_text(Path(out) / "table.md", md + "\n")
    atomic.write_text(Path(out) / "table.csv", df.to_csv(index=False))
    return written[label]


def main(argv: list[str] | None = None) -> int:
    from hydra.errors import HydraException

    from ars.common.config import compose
    from ars.metrics.report import format_table

    own, overrides = split_args(list(sys.argv[1:] if argv is None else argv))
    if "scorer" not in own:
        print(
            f"error: scorer=PRESET is required (a curation preset, e.g. privileged or ars)\nusage: {USAGE}",
            file=sys.stderr,
        )
        return 2
    try:
        cfg = compose([f"curation={own['scorer']}", *overrides])
    except HydraException as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    try:
        size = int(own.get("size", 0)) or None
    except ValueError:
        print(f"error: size={own['size']!r} is not an integer", file=sys.stderr)
        return 2
    out = Path(own.get("out", "outputs/mismatch"))
    label = own.get("label") or cfg.curation.name
    if not label.replace("-", "").replace("_", "").replace(".", "").isalnum():
        print(
            f"error: label={label!r}: use letters, digits, '-', '_' or '.' (it names a folder)",
            file=sys.stderr,
        )
        return 2
    try:
        metrics = run(cfg, Path(own.get("data", "data/mismatch")), out, label, size)
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(format_table(metrics))
    if metrics["failed_pairs"]:
        print(f"{len(metrics['failed_pairs'])} pair(s) left out: a sample failed to score")
    print(f"-> {out / label / 'metrics.json'}; all scorers: {out / 'table.md'}")
    return 0
