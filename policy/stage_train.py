"""The train stage: kept chunks of ``curate/selection.parquet`` -> pools -> stratified BC training.

Writes under ``<run_dir>/train/``: ``checkpoints/<step>/`` (LeRobot format), ``loss.jsonl``, ``tb/``,
``loss.png`` and ``summary.json`` (steps, samples drawn per pool, wall time, final loss).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import OmegaConf

from ars.common import atomic
from ars.common.config import CurateRef, DatasetCfg, PolicyCfg, TrainCfg
from ars.common.errors import MissingInput
from ars.common.stage_inputs import StageInputs
from policy.build import build_policy, camera_args
from policy.chunk_pools import ChunkPools, PoolError
from policy.state_chunks import ENV_STATE, STATE, StateChunks, load_columns
from policy.trainer import TrainSettings, train


@dataclass(frozen=True)
class TrainInputs(StageInputs):
    """What the train stage reads: its group (``train``), the policy to build (``policy``), the episodes the
    chunks come from (``dataset``), where the selection is (``curate.from_run``), and named shared keys:
    ``horizon`` (H, ``curation.horizon``: the chunk curation judged), ``ratio`` (the demo:rollout draws, a
    preset's ``curation.train_ratio`` when it defines its own pools, else ``train.ratio``), ``seed``,
    ``progress_bars``."""

    train: TrainCfg
    policy: PolicyCfg
    dataset: DatasetCfg
    curate: CurateRef
    horizon: int
    ratio: dict[str, float]
    seed: int
    progress_bars: bool

    @classmethod
    def of(cls, cfg: Any) -> TrainInputs:
        ratio = cfg.curation.get("train_ratio") or cfg.train.ratio  # expert_only trains on its own pools
        return cls(
            cfg.train,
            cfg.policy,
            cfg.dataset,
            cfg.curate,
            int(cfg.curation.horizon),
            {k: float(v) for k, v in ratio.items()},
            int(cfg.seed),
            bool(cfg.progress_bars),
        )


def selection_path(cfg: TrainInputs, run_dir: Path) -> Path:
    src = Path(cfg.curate.from_run) if cfg.curate.from_run else Path(run_dir)
    path = src / "curate" / "selection.parquet"
    if not path.is_file():
        raise MissingInput(
            f"no curation selection at {path}; run the curate stage first or set curate.from_run=<run dir>"
        )
    return path


def _chunks(cfg: TrainInputs) -> tuple[Any, dict]:
    """The chunk sampler for the policy's inputs and the input/output dimensions."""
    p, h = cfg.policy, cfg.horizon
    if p.inputs == "image":
        from policy.image_chunks import ImageChunks, cameras_for, dataset_features

        specs = [(d.name, d.repo_id, Path(d.root)) for d in cfg.dataset.datasets]
        cameras = cameras_for(p.get("cameras"), cfg.dataset.camera, dataset_features(specs))
        chunks = ImageChunks(specs, h, cameras, p.state_key)
        return chunks, chunks.dims()
    columns = {
        d.name: load_columns(d.repo_id, Path(d.root), p.state_key, list(p.env_state_keys))
        for d in cfg.dataset.datasets
    }
    c = next(iter(columns.values()))
    dims = {STATE: c.state.shape[1], ENV_STATE: c.env_state.shape[1], "action": c.action.shape[1]}
    return StateChunks(columns, h), dims


def run(cfg: Any, run_dir: Path) -> dict[str, Any]:
    """Run the stage on a composed config (its :class:`TrainInputs`); returns the stage's report entry."""
    return train_stage(TrainInputs.of(cfg), run_dir)


def train_stage(cfg: TrainInputs, run_dir: Path) -> dict[str, Any]:
    """Train on the kept chunks and write ``<run_dir>/train/``; returns the report entry."""
    out = Path(run_dir) / "train"
    selection = pd.read_parquet(selection_path(cfg, run_dir))
    pools = ChunkPools.from_selection(selection)
    p = cfg.policy
    params = OmegaConf.to_container(p.params)
    chunks, dims = _chunks(cfg)
    if p.inputs == "image":  # pi05 takes camera= (one), act cameras= (a list)
        params = {**camera_args(p.name, chunks.cameras), **params}
    import torch

    torch.manual_seed(cfg.seed)  # the same initial weights per seed, whichever method and process
    built = build_policy(p.name, cfg.horizon, dims, chunks.stats(), params)
    t = cfg.train
    ratio = cfg.ratio
    for pool, w in ratio.items():
        if w > 0 and pools.sizes().get(pool, 0) == 0:
            raise PoolError(
                f"train.ratio.{pool}={w:g} but the curation kept no {pool} chunks (no {pool} dataset, or the "
                f"rule dropped them all); set train.ratio.{pool}=0 to train on the other pool only"
            )
    settings = TrainSettings(
        t.steps,
        t.batch_size,
        t.save_every,
        cfg.seed,
        ratio,
        t.grad_clip,
        cfg.progress_bars,
        t.mixed_precision,
    )
    summary = train(out, built, pools, chunks, settings)
    summary["policy"] = p.name
    summary["horizon"] = cfg.horizon
    if not _is_main_process():
        return {**summary, "markdown": ""}
    summary["plot"] = _loss_plot(out)
    atomic.write_json(out / "summary.json", summary)
    return {**summary, "markdown": _markdown(summary, out)}


def _is_main_process() -> bool:
    from accelerate import PartialState

    return PartialState().is_main_process


def _loss_plot(out: Path) -> str | None:
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = out / "loss.jsonl"
    if not path.is_file():
        return None
    h = [json.loads(x) for x in path.read_text().splitlines()]
    fig, ax = plt.subplots(figsize=(5, 3))
    ax.plot([x["step"] for x in h], [x["loss"] for x in h], lw=1)
    ax.set_xlabel("step")
    ax.set_ylabel("training loss")
    ax.set_yscale("log")
    ax.set_title("training loss", fontsize=10)
    fig.tight_layout()
    atomic.write_bytes_with(out / "loss.png", lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return str(out / "loss.png")


def _markdown(s: dict[str, Any], out: Path) -> str:
    lines = [
        f"Policy `{s['policy']}`, chunk size H={s['horizon']}: {s['steps']} steps at batch "
        f"{s['batch_size']}, final loss {s['final_loss']:.4f}, {s['wall_time_s']} s this run"
        + (f" (resumed from `{s['resumed_from']}`)" if s["resumed_from"] else "")
        + ".",
        f"- Pools (kept chunks): {s['pool_sizes']}; sampling ratio {s['ratio']}; drawn this run "
        f"{s['samples_drawn_this_run']}",
        f"- Checkpoints (LeRobot format): {', '.join(s['checkpoints'])} under `{out / 'checkpoints'}`",
    ]
    if s.get("plot"):
        lines += ["", f"![training loss]({Path(s['plot']).relative_to(out.parent)})"]
    return "\n".join(lines)
