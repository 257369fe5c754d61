"""``python -m sim_eval.acceptance`` with the test doubles (the loopback server playing ARS, the reduced
random π0.5, the fixture datasets; see acceptance_smoke.py): every step runs and is reported, a down
endpoint and a missing checkpoint are named failures, and no GPU gives named skips."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent / "policy"))
from tiny_pi05 import install_tiny_tokenizer  # noqa: E402

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def _run(tmp_path: Path, *flags: str, **env_extra: str) -> dict:
    install_tiny_tokenizer(tmp_path / "hf")
    env = dict(os.environ, HF_HOME=str(tmp_path / "hf"), HF_HUB_OFFLINE="1", SVT_LOG="1", **env_extra)
    proc = subprocess.run(
        [sys.executable, str(HERE / "acceptance_smoke.py"), str(tmp_path / "out"), *flags],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["by_name"] = {
        s["name"].split(":")[0] + ":" + s["name"].split(":")[1].strip(): s for s in out["steps"]
    }
    out["stdout"] = proc.stdout
    return out


def _step(r: dict, prefix: str) -> dict:
    return next(s for s in r["steps"] if s["name"].startswith(prefix))


@pytest.mark.libero  # its MuJoCo step renders through EGL
def test_every_step_runs_with_the_test_doubles(tmp_path):
    r = _run(tmp_path)
    assert r["code"] == 0, r["stdout"][-3000:]
    assert [s["name"].split(":")[0] for s in r["steps"]] == ["environment"] * 4 + ["VLM"] * 3 + [
        "policy",
        "evaluation",
    ]
    assert all(set(s) == {"name", "status", "seconds", "figures", "reason", "fix"} for s in r["steps"])
    gpu = _step(r, "environment: torch")
    assert gpu["status"] in ("pass", "skip") and (
        gpu["status"] == "pass" or "no CUDA device" in gpu["reason"]
    )
    for name in ("environment: SAPIEN", "environment: MuJoCo", "environment: free disk", "VLM: endpoint"):
        assert _step(r, name)["status"] == "pass", _step(r, name)
    ars = _step(r, "VLM: ARS")
    assert (
        ars["status"] == "pass"
        and ars["figures"]["episodes"] == 2
        and ars["figures"]["queries_per_trajectory"] > 0
    )
    est = _step(r, "VLM: token")["figures"]
    want = (est["prompt_tokens"] * 0.5 + est["completion_tokens"] * 2) / 1e6
    assert "estimate: 2 episodes" in est["estimate"] and est["usd"] == round(want, 2)
    pol = _step(r, "policy")
    assert pol["status"] == "pass" and pol["figures"]["steps"] == 3 and pol["figures"]["policy"] == "pi05"
    ev = _step(r, "evaluation")
    assert ev["status"] == "pass" and ev["figures"]["rollouts"] == 1 and ev["figures"]["env_steps_per_s"] > 0


def test_a_down_endpoint_and_no_gpu_are_named_and_the_rest_runs(tmp_path):
    # CUDA_VISIBLE_DEVICES="" hides any GPU, so the no-GPU path is checked on every machine
    r = _run(tmp_path, "nocpu", "down", "arg=steps=vlm,policy,evaluation", CUDA_VISIBLE_DEVICES="")
    assert r["code"] == 1
    pre = _step(r, "VLM: endpoint")
    assert pre["status"] == "fail" and "endpoint and model" in pre["reason"] and pre["fix"]
    assert _step(r, "VLM: ARS")["status"] == "skip"
    assert _step(r, "VLM: token")["status"] == "pass"  # the estimate sends no request
    pol = _step(r, "policy")
    assert pol["status"] == "skip" and "no CUDA device" in pol["reason"] and "cpu=true" in pol["fix"]
    assert _step(r, "evaluation")["status"] == "skip"
    assert "What to change:" in r["stdout"] and "Traceback" not in r["stdout"]


def test_a_missing_checkpoint_is_a_named_failure(tmp_path):
    r = _run(tmp_path, "missing", "arg=steps=policy")
    assert r["code"] == 1
    pol = _step(r, "policy")
    assert pol["status"] == "fail" and "no_such_checkpoint" in pol["reason"], pol


@pytest.mark.gpu
def test_on_a_gpu_the_torch_step_passes_and_the_policy_is_fine_tuned_and_rolled_out_there(tmp_path):
    r = _run(tmp_path, "nocpu", "arg=steps=environment,policy,evaluation")
    gpu = _step(r, "environment: torch")
    assert gpu["status"] == "pass", gpu
    assert _step(r, "policy")["status"] == "pass" and _step(r, "evaluation")["status"] == "pass"
