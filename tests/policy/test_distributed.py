"""Training through accelerate: precision resolution, batch split, bf16 on the CPU, and two real
processes (gloo on the CPU) that draw disjoint shards, write one checkpoint set and resume."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from act_helpers import build_act, pools

from policy.distributed import DistributedError, per_rank_batch, resolve_mixed_precision
from policy.sampler import StratifiedSampler
from policy.trainer import TrainSettings, train

SMOKE = Path(__file__).with_name("ddp_smoke.py")


def test_precision_follows_the_policy_dtype_unless_set():
    assert resolve_mixed_precision(None, "bfloat16") == "bf16"
    assert resolve_mixed_precision(None, "float32") == "no"
    assert resolve_mixed_precision(None, None) == "no"  # ACT has no dtype field
    assert resolve_mixed_precision("fp16", "bfloat16") == "fp16"
    with pytest.raises(DistributedError, match="train.mixed_precision='half'"):
        resolve_mixed_precision("half", None)


def test_global_batch_splits_evenly_over_ranks():
    assert per_rank_batch(32, 4) == 8
    with pytest.raises(DistributedError, match="use a multiple of 3"):
        per_rank_batch(32, 3)


def test_bf16_autocast_trains_on_cpu(chunks, tmp_path):
    s = TrainSettings(steps=2, batch_size=4, save_every=2, progress=False, mixed_precision="bf16")
    summary = train(tmp_path, build_act(chunks), pools(), chunks, s)
    assert summary["mixed_precision"] == "bf16" and np.isfinite(summary["final_loss"])
    assert summary["checkpoints"] == ["000002"]


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _launch(tiny_data, out: Path, steps: int) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", SVT_LOG="1")
    env.pop("WORLD_SIZE", None)
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node", "2"]
    cmd += ["--master_addr", "127.0.0.1", "--master_port", str(_free_port())]
    cmd += [str(SMOKE), str(tiny_data["demos"]), str(tiny_data["rollouts"]), str(out), str(steps)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300, cwd=SMOKE.parent)
    if proc.returncode != 0:
        raise AssertionError(f"two-process training failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_two_processes_draw_disjoint_shards_and_resume(tiny_data, tmp_path):
    first = _launch(tiny_data, tmp_path, steps=2)
    s = first["summary"]
    assert s["processes"] == 2 and s["steps"] == 2 and s["checkpoints"] == ["000001", "000002"]
    assert sum(s["samples_drawn_this_run"].values()) == 2 * 4  # the global batch, summed over ranks
    single = StratifiedSampler(pools().sizes(), {"demo": 1.0, "rollout": 1.0}, seed=0)
    expected = [list(single.draw(i)) for i in range(8)]
    rank0, rank1 = first["draws"]
    assert rank0 == expected[0::2] and rank1 == expected[1::2]  # together: the single-process stream
    state = json.loads((tmp_path / "checkpoints" / "000002" / "training_state" / "sampler.json").read_text())
    assert state["world_size"] == 2 and state["position"] == 4
    assert not list((tmp_path / "checkpoints").glob("*.partial"))

    second = _launch(tiny_data, tmp_path, steps=3)
    assert second["summary"]["resumed_from"].endswith("000002")
    assert second["draws"][0] == expected_stream(single, 8, 12)[0::2]
    assert second["draws"][1] == expected_stream(single, 8, 12)[1::2]


def expected_stream(sampler: StratifiedSampler, start: int, stop: int) -> list:
    return [list(sampler.draw(i)) for i in range(start, stop)]
