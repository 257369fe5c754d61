"""The training loop: a fixed number of gradient steps over stratified draws of kept chunks.

Checkpoints every ``save_every`` steps (and at the end) in LeRobot's layout, so LeRobot tools load them:
``checkpoints/<step:06d>/pretrained_model/`` (config, weights, processors) and ``training_state/``
(optimizer, scheduler, RNG, step) plus our ``sampler.json``; ``checkpoints/last`` names the newest.
A rerun resumes from ``last`` with the same sample stream. The loss of every step goes to ``loss.jsonl``, that
of every ``TB_EVERY``-th step to TensorBoard under ``tb/``.

Runs through accelerate (``policy/distributed.py``): mixed precision, and under N processes each rank
draws its shard of the stream with batch ``batch_size / N``; rank 0 alone logs and writes checkpoints.
A resume needs the same number of processes (the sampler state records it).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ars.common import atomic
from policy.chunk_pools import ChunkPools
from policy.sampler import StratifiedSampler
from policy.state_chunks import StateChunks

# TensorBoard (and the progress bar's loss) get every TB_EVERY-th step's loss; loss.jsonl keeps every step. An
# event per step cost a tenth of a small policy's step on one core (its writer thread shares the core).
TB_EVERY = 10


@dataclass(frozen=True)
class TrainSettings:
    steps: int = 200
    batch_size: int = 16
    save_every: int = 100
    seed: int = 0
    ratio: dict | None = None  # pool -> weight; None: demo 1, rollout 1 (only non-empty pools)
    grad_clip: float = 10.0
    progress: bool = True
    mixed_precision: str | None = None  # no | bf16 | fp16; None: from the policy's dtype

    def __post_init__(self) -> None:
        for key in ("steps", "batch_size", "save_every"):
            if getattr(self, key) < 1:
                raise ValueError(f"train.{key} must be >= 1, got {getattr(self, key)}")


def collate(samples: list[dict]) -> dict:
    import torch

    out: dict[str, Any] = {"task": [s["task"] for s in samples]}
    for key in samples[0]:
        if key != "task":
            out[key] = torch.as_tensor(np.stack([s[key] for s in samples]))
    return out


def _next_batch(sampler: StratifiedSampler, pools: ChunkPools, chunks: Any, n: int, drawn: dict) -> dict:
    """The next ``n`` draws of ``sampler`` as one collated batch (counting them in ``drawn``). Sources with a
    ``batch`` method (the in-memory state columns) build it with array indexing; others one sample at a
    time. Either way the batch holds the same values in the same order."""
    pool, index = sampler.take_arrays(n)
    for k, count in enumerate(np.bincount(pool, minlength=len(sampler.pools)).tolist()):
        drawn[sampler.pools[k]] += count
    refs = pools.gather(sampler.pools, pool, index)
    if hasattr(chunks, "batch"):
        import torch

        b = chunks.batch(refs)
        return {k: v if k == "task" else torch.as_tensor(v) for k, v in b.items()}
    return collate([chunks.sample(r) for r in refs.refs()])


def _ckpt_name(step: int) -> str:
    return f"{step:06d}"


def save(
    out: Path,
    step: int,
    built: Any,
    optimizer: Any,
    scheduler: Any,
    sampler: StratifiedSampler,
    policy: Any = None,
) -> Path:
    """Write checkpoint ``step`` atomically; ``policy`` is the unwrapped module (default built.policy)."""
    from lerobot.common.train_utils import save_training_state

    d = out / "checkpoints" / _ckpt_name(step)
    tmp = d.with_name(d.name + ".partial")
    pm = tmp / "pretrained_model"
    (policy if policy is not None else built.policy).save_pretrained(pm)
    built.preprocessor.save_pretrained(pm)
    built.postprocessor.save_pretrained(pm)
    save_training_state(tmp, step, optimizer, scheduler)
    atomic.write_json(tmp / "training_state" / "sampler.json", sampler.state_dict())
    if d.exists():
        import shutil

        shutil.rmtree(d)
    tmp.rename(d)  # a checkpoint appears whole or not at all
    atomic.write_text(out / "checkpoints" / "last", _ckpt_name(step) + "\n")
    return d


def latest(out: Path) -> Path | None:
    marker = out / "checkpoints" / "last"
    if not marker.is_file():
        return None
    d = out / "checkpoints" / marker.read_text().strip()
    return d if d.is_dir() else None


def _restore(last: Path, policy: Any, optimizer: Any, scheduler: Any, sampler: StratifiedSampler):
    """Load weights, optimizer, scheduler and sampler position of checkpoint ``last``; returns the step."""
    from lerobot.common.train_utils import load_training_state
    from safetensors.torch import load_file

    policy.load_state_dict(load_file(last / "pretrained_model" / "model.safetensors"))
    step, optimizer, scheduler = load_training_state(last, optimizer, scheduler)
    state = json.loads((last / "training_state" / "sampler.json").read_text())
    state["rank"] = sampler.rank  # rank 0 saved it; every rank is at the same position
    sampler.load_state_dict(state)
    return step


def train(out: Path, built: Any, pools: ChunkPools, chunks: StateChunks, s: TrainSettings) -> dict[str, Any]:
    """Train (or resume) and return the training summary (identical on every rank)."""
    import torch
    from torch.utils.tensorboard import SummaryWriter

    from policy.distributed import make_accelerator, per_rank_batch, resolve_mixed_precision

    policy = built.policy
    cfg = policy.config
    precision = resolve_mixed_precision(s.mixed_precision, getattr(cfg, "dtype", None))
    acc = make_accelerator(precision, getattr(cfg, "device", None))
    rank_batch = per_rank_batch(s.batch_size, acc.num_processes)
    main = acc.is_main_process
    torch.manual_seed(s.seed)
    out = Path(out)
    sizes = pools.sizes()
    ratio = s.ratio or {p: 1.0 for p, n in sizes.items() if n > 0}
    sampler = StratifiedSampler(
        sizes, ratio, seed=s.seed, rank=acc.process_index, world_size=acc.num_processes
    )
    optimizer = cfg.get_optimizer_preset().build(policy.get_optim_params())
    sched_cfg = cfg.get_scheduler_preset()
    scheduler = sched_cfg.build(optimizer, s.steps) if sched_cfg is not None else None

    step, resumed_from = 0, None
    last = latest(out)
    if last is not None:
        step = _restore(last, policy, optimizer, scheduler, sampler)
        resumed_from = str(last)
    if scheduler is not None:
        model, optimizer, scheduler = acc.prepare(policy, optimizer, scheduler)
    else:
        model, optimizer = acc.prepare(policy, optimizer)
    drawn = dict.fromkeys(sizes, 0)
    history_path = out / "loss.jsonl"
    history = [json.loads(x) for x in history_path.read_text().splitlines()] if history_path.is_file() else []
    history = [h for h in history if h["step"] <= step]
    writer = SummaryWriter(str(out / "tb")) if main else None
    model.train()
    t0 = time.perf_counter()
    from ars.common.progress import progress_bar

    bar = progress_bar(
        total=s.steps,
        initial=step,
        desc="training",
        unit="step",
        disable=not (s.progress and main),
    )
    loss_value = float("nan")
    while step < s.steps:
        batch = built.preprocessor(_next_batch(sampler, pools, chunks, rank_batch, drawn))
        with acc.autocast():
            loss, _ = model(batch)
        optimizer.zero_grad()
        acc.backward(loss)
        acc.clip_grad_norm_(model.parameters(), s.grad_clip)
        optimizer.step()
        if scheduler is not None:
            scheduler.step()
        step += 1
        loss_value = float(acc.reduce(loss.detach().float(), reduction="mean"))
        history.append({"step": step, "loss": loss_value})
        if writer is not None and (step % TB_EVERY == 0 or step == s.steps):
            writer.add_scalar("train/loss", loss_value, step)
        bar.update(1)
        if step % TB_EVERY == 0:
            bar.set_postfix(loss=f"{loss_value:.3f}", refresh=False)
        if step % s.save_every == 0 or step == s.steps:
            if main:
                atomic.write_text(history_path, "".join(json.dumps(h) + "\n" for h in history))
                save(out, step, built, optimizer, scheduler, sampler, acc.unwrap_model(model))
            acc.wait_for_everyone()
    bar.close()
    if writer is not None:
        writer.close()
    drawn_all = {
        p: int(acc.reduce(torch.tensor(n, device=acc.device), reduction="sum")) for p, n in drawn.items()
    }
    return {
        "steps": step,
        "batch_size": s.batch_size,
        "processes": acc.num_processes,
        "mixed_precision": precision,
        "pool_sizes": sizes,
        "ratio": ratio,
        "samples_drawn_this_run": drawn_all,
        "resumed_from": resumed_from,
        "wall_time_s": round(time.perf_counter() - t0, 2),
        "final_loss": history[-1]["loss"] if history else None,
        "checkpoints": sorted(p.name for p in (out / "checkpoints").iterdir() if p.is_dir()),
    }
