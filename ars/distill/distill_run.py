"""One distillation run: teacher curves + dataset -> a trained progress model in ``out/model``.

Checks every input before anything is decoded or written (labelled share or episodes, cameras and state
the dataset records, no ``privileged.*`` input, the teacher matching the dataset, the out folder), then
decodes the labelled episodes once, trains (:mod:`ars.distill.train`) and writes ``summary.json``,
``loss.jsonl``, ``loss.png`` and the model. Progress is in [0, 1]; episodes are global indices.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch

from ars.common import atomic
from ars.data.lerobot_io import EpisodeCatalog
from ars.distill import teacher as teacher_curves
from ars.distill import teacher_source
from ars.distill.configuration_progress import PRIVILEGED_PREFIX, ProgressConfig
from ars.distill.episodes import load_episodes, state_stats
from ars.distill.errors import PrivilegedInput
from ars.distill.held_out import uncertainty_scale
from ars.distill.modeling_progress import ProgressRewardModel
from ars.distill.run_folder import claim, save_model, write_loss_plot
from ars.distill.subset import (
    HELD_OUT_SHARE,
    check_listed,
    choose_labelled,
    parse_labelled,
    split_held_out,
)
from ars.distill.train import TrainSettings, evaluate, predict, train
from ars.distill.training_errors import DatasetCameraMissing


@dataclass(frozen=True)
class ModelSettings:
    """The network's sizes (see :class:`~ars.distill.configuration_progress.ProgressConfig`); ``width`` is
    both a camera frame's feature width and the state MLP's."""

    image_size: int = 64
    frame_stack: int = 4
    ensemble: int = 5
    conv_channels: tuple[int, ...] = (16, 32, 32)
    width: int = 64
    task_dim: int = 16
    head_hidden: tuple[int, ...] = (128, 128)


@dataclass(frozen=True)
class DistillRequest:
    """What ``python -m ars.distill`` was asked (see its usage)."""

    teacher: str
    out: Path
    dataset: str | None = None
    labelled: str = "1.0"
    cameras: tuple[str, ...] = ()  # empty: the teacher run's camera (a table: the dataset's first camera)
    state_key: str = "observation.state"
    review: str | None = None
    resume: bool = False
    seed: int = 0
    model: ModelSettings = field(default_factory=ModelSettings)
    train: TrainSettings = field(default_factory=TrainSettings)


def check_inputs(source: teacher_source.TeacherSource, cameras: tuple[str, ...], state_key: str) -> None:
    """Every dataset records the cameras (as video) and the state: else a named error listing its keys."""
    asked = sorted({k for k in (*cameras, state_key) if k.startswith(PRIVILEGED_PREFIX)})
    if asked:
        raise PrivilegedInput(
            f"{', '.join(asked)}: the progress model reads only what a real robot records; "
            f"'{PRIVILEGED_PREFIX}*' features are simulator-only. Give camera= / state= keys a robot records"
        )
    if not cameras:
        raise DatasetCameraMissing(f"{source.specs[0].root} records no camera (video feature) to train on")
    for spec in source.specs:
        have = teacher_source.video_keys(spec.root)
        missing = [c for c in cameras if c not in have]
        if missing:
            raise DatasetCameraMissing(
                f"dataset {spec.name} ({spec.root}) has no camera {', '.join(missing)}; "
                f"its cameras are: {', '.join(have) or 'none'}"
            )
        features = teacher_source.feature_keys(spec.root)
        if state_key not in features or features[state_key].get("dtype") in ("video", "image"):
            numeric = [k for k, f in features.items() if f.get("dtype") not in ("video", "image", "string")]
            raise DatasetCameraMissing(
                f"dataset {spec.name} has no state feature {state_key!r}; its per-frame features are: "
                f"{', '.join(numeric)}"
            )


def identity(req: DistillRequest, source: teacher_source.TeacherSource, cameras: tuple[str, ...]) -> dict:
    """What makes this run this run (``run.json``): everything but ``steps`` and ``resume``."""
    settings = {k: v for k, v in asdict(req.train).items() if k not in ("steps", "seed")}  # seed: above
    return {
        "teacher": str(source.table.resolve()),
        "teacher_sha256": hashlib.sha256(source.table.read_bytes()).hexdigest()[:16],
        "datasets": [{"name": s.name, "root": str(Path(s.root).resolve())} for s in source.specs],
        "cameras": list(cameras),
        "state_key": req.state_key,
        "labelled": parse_labelled(req.labelled),
        "seed": req.seed,
        "review": str(Path(req.review).resolve()) if req.review else None,
        "model": asdict(req.model),
        "train": settings,
    }


def labelled_by_dataset(chosen: list[int], keys: dict, specs: tuple) -> dict[str, list[int]]:
    """Global labelled episodes -> {resolved dataset root: ascending local indices}."""
    roots = {s.name: str(Path(s.root).resolve()) for s in specs}
    out: dict[str, list[int]] = {}
    for ep in chosen:
        out.setdefault(roots[keys[ep].dataset], []).append(int(keys[ep].local_index))
    return {root: sorted(v) for root, v in out.items()}


def run(req: DistillRequest) -> dict[str, Any]:
    """Train the model; returns the summary also written to ``out/summary.json``."""
    started = time.perf_counter()
    labelled = parse_labelled(req.labelled)
    source = teacher_source.resolve(req.teacher, req.dataset)
    cameras = tuple(req.cameras) or (source.camera,)
    check_inputs(source, cameras, req.state_key)
    catalogs = {cam: EpisodeCatalog(list(source.specs), cam, source.outcome) for cam in cameras}
    first = catalogs[cameras[0]]
    keys = {k.index: k for k in first.keys()}
    if isinstance(labelled, tuple):
        check_listed(labelled, keys)
    curves = teacher_curves.load(source, first, labelled if isinstance(labelled, tuple) else None, req.review)
    tasks = {e: first.open(keys[e]).instruction for e in curves.episodes}  # metadata only, no frames
    chosen = choose_labelled(curves.episodes, labelled, req.seed, tasks)  # stratified by task
    train_ids, held_ids = split_held_out(chosen, req.seed, HELD_OUT_SHARE)
    out = Path(req.out)
    claim(out, identity(req, source, cameras), req.resume)

    m = req.model
    episodes = load_episodes(
        catalogs, keys, chosen, curves.progress, curves.native, req.state_key, m.image_size
    )
    train_eps, held_eps = [episodes[e] for e in train_ids], [episodes[e] for e in held_ids]
    config = ProgressConfig(
        camera_keys=list(cameras), state_key=req.state_key, state_dim=int(train_eps[0].state.shape[1]),
        image_size=m.image_size, tasks=sorted({e.task for e in episodes.values()}), frame_stack=m.frame_stack,
        ensemble=m.ensemble, conv_channels=m.conv_channels, frame_dim=m.width, state_hidden=m.width,
        task_dim=m.task_dim, head_hidden=m.head_hidden, device="cpu",
    )  # fmt: skip
    torch.manual_seed(req.seed)
    model = ProgressRewardModel(config)
    model.set_state_stats(*state_stats(train_eps))
    result = train(model, train_eps, held_eps, req.train, out, resume=req.resume)
    before = evaluate(model, held_eps)["coverage_80"]
    scale = uncertainty_scale(
        predict(model, held_eps),
        {e.index: e.target.numpy() for e in held_eps},
        {e.index: e.native for e in held_eps},
    )
    model.set_uncertainty_scale(scale)  # the spread, calibrated on the held-out episodes
    figures = evaluate(model, held_eps)
    model_dir = save_model(model, out)
    plot = write_loss_plot(out, result["loss"])
    summary = {
        "teacher": str(source.table),
        "datasets": [{"name": s.name, "root": str(s.root)} for s in source.specs],
        "cameras": list(cameras),
        "state_key": req.state_key,
        "tasks": config.tasks,
        "episodes": {
            "teacher": len(curves.episodes),
            "labelled": len(chosen),
            "train": len(train_ids),
            "held_out": len(held_ids),
            "labelled_episodes": chosen,
            # dataset root (resolved) -> the dataset's own episode indices: what a cascade matches on
            "labelled_by_dataset": labelled_by_dataset(chosen, keys, source.specs),
            "train_episodes": train_ids,
            "held_out_episodes": held_ids,
        },
        "review": curves.review,
        "steps": result["steps"],
        "best_step": result["best_step"],
        "best_held_out_loss": result["best_held_out_loss"],
        "stopped_early": result["stopped_early"],
        "resumed_from": result["resumed_from"],
        "held_out": {
            "correlation_median": figures["correlation_median"],
            "mae": figures["mae"],
            "mse": figures["mse"],
            "calibration": {
                "interval": "mean +- 1.28 sigma (80 %)",
                "uncertainty_scale": scale,
                "coverage": figures["coverage_80"],  # after scaling: fitted on these episodes
                "coverage_unscaled": before,
            },
            "correlation": figures["correlation"],
            "episodes_without_correlation": figures["episodes_without_correlation"],
            "frames": figures["frames"],
        },
        "model": str(model_dir),
        "loss_plot": str(plot) if plot else None,
        "seconds": round(time.perf_counter() - started, 2),
    }
    atomic.write_json(out / "summary.json", summary)
    return summary
