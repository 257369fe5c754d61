"""The progress model of the benchmark's ``distilled`` and ``cascade`` rows, made once per data set and
labelled subset (like a scorer's cache, every training seed of the grid shares it).

``make benchmark`` calls :func:`ensure_model` before the grid when either row is to run:

1. the rollouts' camera is rendered on demand at ``dataset.build.image_size`` (64 px), by the data step's
   one renderer (:func:`sim_eval.datagen.frames_on_demand.ensure_rendered`, shared with the jobs);
2. the teacher: privileged progress of every rollout (``app:privileged-progress``), written as a progress
   table with the data's fingerprint (``<data>/distilled/teacher_privileged.parquet``); the model sees
   only the labelled share of it;
3. ``python -m ars.distill`` on a seeded 20 % of the rollouts (``labelled=0.2 seed=0``), camera +
   ``observation.state`` only, into ``<data>/distilled/privileged_l20_s0`` (resumed when interrupted);
4. the figures on the rollouts it never saw (:mod:`sim_eval.distill_figures`), the model's curves scored
   the way the ``distilled`` scorer scores them, written to ``figures.json`` in the same folder with the
   seconds each step took (the rows' cost).

Each step is skipped when its output is there and matches; ``figures.json`` is written last.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ars.common import atomic
from ars.common.progress import progress_bar
from sim_eval.distill_figures import FIGURES_FILE, MODEL_SUBDIR, unseen_figures, verdicts

LABELLED = "0.2"
SEED = 0
SHIFT = 4  # random-shift augmentation, pixels at 64 px (the dev design: see docs/benchmarks.md)
TEACHER_TABLE = "teacher_privileged.parquet"
SECONDS_KEY = "seconds"  # table metadata: how long scoring the teacher table took
ROWS = ("distilled", "cascade")
VERSION = 2  # bump when what the folder holds changes


def model_root(data: Path) -> Path:
    return Path(data) / MODEL_SUBDIR


def _catalog(root: Path, camera: str) -> Any:
    from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec
    from sim_eval.datagen.benchmark_data import KINDS

    name, repo_id = KINDS["rollout"]
    return EpisodeCatalog(
        [DatasetSpec(name, repo_id, Path(root), "rollout")], camera, OutcomeSpec("feature", "next.success")
    )


def write_teacher_table(root: Path, camera: str, table: Path, progress: bool = True) -> float:
    """Privileged progress of every episode of the rollouts at ``root`` -> ``table`` (episode_index,
    frame_index, progress; the data fingerprint and the seconds it took in its metadata). Returns those
    seconds, also when the table there already matches the data and is reused."""
    from ars.common.table_meta import read_table
    from ars.data.progress_table import FINGERPRINT_KEY, catalog_fingerprint
    from ars.scorers.privileged import PrivilegedScorer

    catalog = _catalog(root, camera)
    fp = catalog_fingerprint(catalog)
    if table.is_file():
        meta = read_table(table, "progress table")[1]
        if meta.get(FINGERPRINT_KEY) == fp:
            catalog.close()
            return float(meta.get(SECONDS_KEY) or 0.0)  # what writing it took, when it was written
    t0 = time.perf_counter()
    scorer = PrivilegedScorer()
    rows = []
    for k in progress_bar(
        catalog.keys(), desc="teacher: privileged progress", unit="ep", disable=not progress
    ):
        s = scorer.score(catalog.open(k))
        rows.append(pd.DataFrame({"episode_index": k.index, "frame_index": s.frames, "progress": s.progress}))
    catalog.close()
    seconds = time.perf_counter() - t0
    meta = {FINGERPRINT_KEY: fp, SECONDS_KEY: f"{seconds:.2f}"}
    atomic.write_parquet(table, pd.concat(rows, ignore_index=True), meta)
    return seconds


def _train(table: Path, root: Path, camera: str, out: Path) -> float:
    from ars.distill.distill_run import DistillRequest, run
    from ars.distill.train import TrainSettings

    if (out / "summary.json").is_file():
        return 0.0
    resume = (out / "run.json").is_file() and any(p.name != "run.json" for p in out.iterdir())
    req = DistillRequest(
        teacher=str(table), out=out, dataset=str(root), labelled=LABELLED, cameras=(camera,), seed=SEED,
        resume=resume, train=TrainSettings(shift=SHIFT),
    )  # fmt: skip
    return float(run(req)["seconds"])


@contextmanager
def _all_cores() -> Iterator[None]:
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(max(1, os.cpu_count() or 1))
    try:
        yield
    finally:
        torch.set_num_threads(before)


def model_curves(model_dir: Path, root: Path, camera: str, progress: bool = True) -> dict:
    """episode -> (progress (T+1,), uncertainty (T+1,)) of the model on every rollout, as the
    ``distilled`` scorer computes them."""
    from ars.scorers.distilled import DistilledScorer

    scorer = DistilledScorer(str(model_dir))
    catalog = _catalog(root, camera)
    out = {}
    for k in progress_bar(catalog.keys(), desc="model on every rollout", unit="ep", disable=not progress):
        s = scorer.score(catalog.open(k))
        out[k.index] = (np.asarray(s.progress), np.asarray(s.extra["uncertainty"]))
    catalog.close()
    return out


def ensure_model(
    data: Path, camera: str, image_size: int, horizon: int, workers: int = 2, progress: bool = True, log=print
) -> dict:
    """Render, write the teacher table, train and measure (each only when missing); returns figures.json's
    content."""
    from ars.data import progress_table
    from ars.data.curve import densify
    from sim_eval.datagen.benchmark_data import EPISODES_TABLE
    from sim_eval.datagen.frames_on_demand import ensure_rendered, rendered_dir

    out = model_root(data)
    figures_path = out / FIGURES_FILE
    if figures_path.is_file():
        done = json.loads(figures_path.read_text())
        if done.get("version") == VERSION:
            return done
    seconds: dict[str, float] = {}
    t0 = time.perf_counter()
    root = ensure_rendered(Path(data), {"rollout": None}, image_size, progress, log, workers)["rollout"]
    manifest = rendered_dir(Path(data), image_size) / f"{Path(root).name}.json"
    seconds["render"] = (
        float(json.loads(manifest.read_text()).get("seconds", 0.0)) if manifest.is_file() else 0.0
    )  # the render's own time, whenever it ran (it is shared with the jobs' data step)
    seconds["render_wait"] = round(time.perf_counter() - t0, 2)
    table = out.parent / TEACHER_TABLE
    seconds["teacher"] = round(write_teacher_table(root, camera, table, progress), 2)
    log(f"benchmark: training the progress model on {100 * float(LABELLED):.0f} % of the rollouts -> {out}")
    with _all_cores():  # nothing else runs yet (make benchmark sets OMP_NUM_THREADS=1 for the grid's jobs)
        seconds["train"] = round(_train(table, root, camera, out), 2)
    summary = json.loads((out / "summary.json").read_text())
    if not seconds["train"]:
        seconds["train"] = float(summary.get("seconds") or 0.0)
    t1 = time.perf_counter()
    model = model_curves(out / "model", root, camera, progress)
    seconds["score_all"] = round(time.perf_counter() - t1, 2)
    df, _ = progress_table.read(table)
    teacher = {
        int(e): densify(g.frame_index.to_numpy(np.int64), g.progress.to_numpy(), len(model[int(e)][0]) - 1)
        for e, g in df.groupby("episode_index")
    }
    scen = pd.read_parquet(Path(data) / "rollouts" / EPISODES_TABLE)
    scenarios = dict(zip(scen.episode_index.astype(int), scen.scenario.astype(str), strict=True))
    labelled = set(int(e) for e in summary["episodes"]["labelled_episodes"])
    figures = unseen_figures(teacher, model, labelled, horizon, scenarios)
    result = {
        "version": VERSION,
        "model": str(out / "model"),
        "teacher": "privileged (app:privileged-progress)",
        "labelled": LABELLED,
        "seed": SEED,
        "labelled_episodes": len(labelled),
        "rollouts": len(model),
        "variant": "causal (frames <= t); no full-context variant is built",
        "held_out": summary.get("held_out"),
        "unseen": figures,
        "verdicts": verdicts(figures),
        "seconds": seconds,
        "cost_s": round(seconds["render"] + seconds["teacher"] + seconds["train"], 2),
    }
    atomic.write_json(figures_path, result)
    return result
