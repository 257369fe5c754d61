"""The training loop of the progress model: Adam for a fixed number of steps on the labelled train episodes,
held-out MSE every ``eval_every`` steps (the best model is kept: early stopping by held-out loss), and a
checkpoint every ``checkpoint_every`` steps that a rerun with ``resume`` continues exactly.

Files under ``out``: ``loss.jsonl`` (one row per evaluation: step, train loss since the previous row,
held-out loss), ``checkpoint/state.pt`` (model, optimizer, step, best model so far, RNG state). Every file
is written atomically. CPU by default (the model's config names its device).

Exactness of ``resume``: batches are a pure function of (seed, step) (:mod:`ars.distill.batches`) and the
checkpoint restores weights, Adam's moments and the best-so-far bookkeeping, so a run resumed from a
checkpoint taken at an evaluation step ends with the same weights as an uninterrupted run, bit for bit on
the same machine and thread count. (A run stopped by a shorter ``steps=`` also evaluates at its last step;
when that step is off the ``eval_every`` grid, that extra evaluation may pick a different best model.)
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ars.common import atomic
from ars.common.progress import progress_bar
from ars.distill.batches import make_batch
from ars.distill.episodes import TrainingEpisode
from ars.distill.held_out import held_out_figures
from ars.distill.modeling_progress import ProgressRewardModel
from ars.distill.training_errors import TrainSettingsError

log = logging.getLogger(__name__)
CHECKPOINT = Path("checkpoint") / "state.pt"
LOSS_FILE = "loss.jsonl"


@dataclass(frozen=True)
class TrainSettings:
    """Args:
    steps: optimizer steps in all (a resumed run continues up to this many).
    batch_size: frames per step.
    lr: Adam's learning rate.
    eval_every: steps between held-out evaluations (the last step is evaluated too).
    checkpoint_every: steps between checkpoints, a multiple of ``eval_every`` (and at the last step).
    patience: evaluations without a better held-out loss before stopping; 0 runs every step.
    bootstrap: Poisson(1) weights per item and head, so the ensemble's heads see different resamples.
    shift: random-shift augmentation of the training frames, in pixels (0: none; see
        :func:`~ars.distill.batches.shift_stacks`).
    weight_decay: AdamW's decoupled weight decay (0: plain Adam).
    seed: the batches' seed (the model's initialisation is seeded by the caller).
    """

    steps: int = 2000
    batch_size: int = 64
    lr: float = 1e-3
    eval_every: int = 100
    checkpoint_every: int = 500
    patience: int = 0
    bootstrap: bool = True
    seed: int = 0
    shift: int = 4
    weight_decay: float = 0.0

    def __post_init__(self) -> None:
        low = {
            k: v
            for k, v in asdict(self).items()
            if k in ("steps", "batch_size", "eval_every", "checkpoint_every") and v < 1
        }
        if low:
            raise TrainSettingsError(
                f"{low}: steps, batch_size, eval_every and checkpoint_every must be >= 1"
            )
        if self.shift < 0 or self.weight_decay < 0:
            raise TrainSettingsError(
                f"shift={self.shift} and weight_decay={self.weight_decay} must be >= 0 (0 turns them off)"
            )
        if self.checkpoint_every % self.eval_every:
            raise TrainSettingsError(
                f"checkpoint_every={self.checkpoint_every} is not a multiple of "
                f"eval_every={self.eval_every}: "
                "checkpoints are taken at evaluation steps, so resuming one continues the run exactly"
            )
        if not self.lr > 0 or self.patience < 0:
            raise TrainSettingsError(f"lr={self.lr} must be > 0 and patience={self.patience} >= 0")


@dataclass
class _Best:
    step: int = 0
    loss: float = float("inf")
    state: dict[str, torch.Tensor] | None = None
    since: int = 0  # evaluations since the best one


def _copy(state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    return {k: v.detach().clone() for k, v in state.items()}


@torch.no_grad()
def predict(
    model: ProgressRewardModel, episodes: Sequence[TrainingEpisode]
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Episode -> (progress (T+1,), uncertainty (T+1,)) of ``model`` at every frame."""
    was_training = model.training
    model.eval()
    out = {}
    for e in episodes:
        p, s = model.progress_and_uncertainty(e.frames, e.state, e.task)
        out[e.index] = (p.cpu().numpy(), s.cpu().numpy())
    model.train(was_training)
    return out


def evaluate(model: ProgressRewardModel, episodes: Sequence[TrainingEpisode]) -> dict[str, Any]:
    """:func:`~ars.distill.held_out.held_out_figures` of ``model`` on ``episodes``."""
    return held_out_figures(
        predict(model, episodes),
        {e.index: e.target.numpy() for e in episodes},
        {e.index: e.native for e in episodes},
    )


def _save_checkpoint(out: Path, step: int, model, optimizer, best: _Best, pending: list[float]) -> None:
    state = {
        "step": step,
        "model": model.state_dict(),
        "optimizer": optimizer.state_dict(),
        "best": {"step": best.step, "loss": best.loss, "state": best.state, "since": best.since},
        "pending_train_losses": list(pending),
        "torch_rng": torch.get_rng_state(),
    }
    atomic.write_bytes_with(out / CHECKPOINT, lambda p: torch.save(state, p))


def _load_checkpoint(out: Path, model, optimizer) -> tuple[int, _Best, list[float], list[dict]]:
    state = torch.load(out / CHECKPOINT, map_location="cpu", weights_only=False)
    model.load_state_dict(state["model"])
    optimizer.load_state_dict(state["optimizer"])
    torch.set_rng_state(state["torch_rng"])
    b = state["best"]
    step = int(state["step"])
    rows = []
    if (out / LOSS_FILE).is_file():
        rows = [
            r for r in map(json.loads, (out / LOSS_FILE).read_text().splitlines()) if r and r["step"] <= step
        ]
    return (
        step,
        _Best(b["step"], b["loss"], b["state"], b["since"]),
        list(state["pending_train_losses"]),
        rows,
    )


def train(
    model: ProgressRewardModel,
    train_episodes: Sequence[TrainingEpisode],
    held_out: Sequence[TrainingEpisode],
    settings: TrainSettings,
    out: Path,
    resume: bool = False,
) -> dict[str, Any]:
    """Train ``model`` in place and leave it holding the best weights (lowest held-out loss).

    Returns {"steps": steps run in all, "best_step", "best_held_out_loss", "resumed_from", "stopped_early",
    "loss": the loss rows}.
    """
    out = Path(out)
    cfg = model.config
    optimizer = (
        torch.optim.AdamW(model.parameters(), lr=settings.lr, weight_decay=settings.weight_decay)
        if settings.weight_decay
        else torch.optim.Adam(model.parameters(), lr=settings.lr)
    )
    step, best, pending, rows = 0, _Best(), [], []
    resumed_from = None
    if resume and (out / CHECKPOINT).is_file():
        step, best, pending, rows = _load_checkpoint(out, model, optimizer)
        resumed_from = step
        log.info("resuming from step %d (%s)", step, out / CHECKPOINT)
    stopped_early = bool(settings.patience and best.since >= settings.patience)
    model.train()
    bar = progress_bar(total=settings.steps, initial=min(step, settings.steps), desc="distill", unit="step")
    while step < settings.steps and not stopped_early:
        step += 1
        batch = make_batch(
            train_episodes, step, settings.seed, settings.batch_size, cfg.frame_stack, cfg.state_key,
            cfg.task_key, cfg.target_key, cfg.head_mask_key if settings.bootstrap else None, cfg.ensemble,
            settings.shift,
        )  # fmt: skip
        loss, _ = model(batch)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        pending.append(float(loss.detach()))
        bar.update(1)
        last = step == settings.steps
        if step % settings.eval_every == 0 or last:
            held = evaluate(model, held_out)["mse"]
            rows.append({"step": step, "train_loss": float(np.mean(pending)), "held_out_loss": held})
            pending = []
            if held < best.loss:
                best = _Best(step, held, _copy(model.state_dict()), 0)
            else:
                best.since += 1
            stopped_early = bool(settings.patience and best.since >= settings.patience)
            atomic.write_text(out / LOSS_FILE, "".join(json.dumps(r) + "\n" for r in rows))
            bar.set_postfix(train=f"{rows[-1]['train_loss']:.4f}", held_out=f"{held:.4f}", best=best.step)
        if step % settings.checkpoint_every == 0 or last or stopped_early:
            _save_checkpoint(out, step, model, optimizer, best, pending)
    bar.close()
    if best.state is not None:
        model.load_state_dict(best.state)
    model.eval()
    return {
        "steps": step,
        "best_step": best.step,
        "best_held_out_loss": best.loss if best.state is not None else None,
        "resumed_from": resumed_from,
        "stopped_early": stopped_early,
        "loss": rows,
    }
