"""Processes and precision for training through HuggingFace accelerate (as ``lerobot-train`` does).

One process by default; ``accelerate launch --num_processes N train.py ...`` (or ``torchrun``) gives N
ranks, each drawing a disjoint shard of the sample stream with batch ``batch_size / N`` so the global
batch stays ``train.batch_size``. Mixed precision is ``train.mixed_precision`` (``no``, ``bf16``,
``fp16``) or, when null, follows the policy's ``dtype`` the way LeRobot does (bfloat16 -> bf16).
"""

from __future__ import annotations

from typing import Any

from ars.common.errors import ArsError

PRECISIONS = ("no", "bf16", "fp16")
_FROM_DTYPE = {"bfloat16": "bf16", "float16": "fp16", "float32": "no"}


class DistributedError(ArsError, ValueError):
    """Bad process or precision settings; the message names the key and the fix."""


def resolve_mixed_precision(setting: str | None, policy_dtype: str | None) -> str:
    """``train.mixed_precision`` if set, else the one the policy's dtype implies, else ``no``."""
    if setting is not None:
        if setting not in PRECISIONS:
            raise DistributedError(
                f"train.mixed_precision={setting!r} is not one of {', '.join(PRECISIONS)} (or null)"
            )
        return setting
    return _FROM_DTYPE.get(str(policy_dtype), "no")


def per_rank_batch(global_batch: int, world_size: int) -> int:
    """Each rank's batch; the global batch must split evenly over the ranks."""
    if global_batch % world_size:
        raise DistributedError(
            f"train.batch_size={global_batch} does not split over {world_size} processes; "
            f"use a multiple of {world_size}"
        )
    return global_batch // world_size


def on_cpu(device: str | None) -> bool:
    """Whether a policy with ``device`` (None: CUDA when available) trains on the CPU."""
    if device is None:
        import torch

        return not torch.cuda.is_available()
    return str(device) == "cpu"


def make_accelerator(mixed_precision: str, device: str | None) -> Any:
    """An ``Accelerator`` on the policy's device type (``cpu`` forces CPU even where GPUs exist)."""
    from accelerate import Accelerator
    from accelerate.state import AcceleratorState
    from accelerate.utils import DistributedDataParallelKwargs

    if launched_world_size() == 1 and hasattr(AcceleratorState, "_reset_state"):
        # accelerate keeps one process-wide state; a second training in the same process (a notebook,
        # the tests) may use another precision.
        AcceleratorState._reset_state(reset_partial_state=True)
    return Accelerator(
        mixed_precision=mixed_precision,
        cpu=on_cpu(device),
        step_scheduler_with_optimizer=False,  # one scheduler step per optimizer step, whatever N is
        kwargs_handlers=[DistributedDataParallelKwargs(find_unused_parameters=True)],
    )


def launched_world_size() -> int:
    """Processes started by ``accelerate launch`` / ``torchrun`` (their ``WORLD_SIZE``), else 1."""
    import os

    return int(os.environ.get("WORLD_SIZE", "1") or 1)


def process_state(device: str | None) -> Any:
    """accelerate's process state (rank, world size, barriers), on the device the trainer will use."""
    from accelerate import PartialState

    return PartialState(cpu=on_cpu(device))
