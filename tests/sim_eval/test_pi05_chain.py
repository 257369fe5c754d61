"""π0.5 through the train and evaluate stages: a reduced random PI05 (TEST DOUBLE sizes, see
tests/policy/tiny_pi05.py) trains two steps on kept chunks with images, resumes, and is rolled out with
camera input in the ManiSkill scene. Also: a missing pretrained π0.5 fails with where it looked and how
to provide the weights."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ars.config import REPO_ROOT

POLICY_TESTS = Path(__file__).parent.parent / "policy"
sys.path.insert(0, str(POLICY_TESTS))
from tiny_pi05 import install_tiny_tokenizer  # noqa: E402

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def test_reduced_pi05_trains_resumes_and_is_evaluated(renderer, tmp_path):
    install_tiny_tokenizer(tmp_path / "hf")
    env = dict(os.environ, HF_HOME=str(tmp_path / "hf"), HF_HUB_OFFLINE="1", SVT_LOG="1")
    proc = subprocess.run(
        [sys.executable, str(POLICY_TESTS / "pi05_chain_smoke.py"), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    assert r["train"]["steps"] == 2 and r["train"]["checkpoints"] == ["000001", "000002"]
    assert r["resumed"]["steps"] == 3 and r["resumed"]["resumed_from"].endswith("000002")
    assert sum(r["resumed"]["samples_drawn_this_run"].values()) == 2
    assert [c["step"] for c in r["evaluate"]] == [1, 2, 3]
    assert r["finetuned_from_local"] == 1


def test_missing_pi05_weights_say_where_and_how(tiny_data, tmp_path):
    env = dict(os.environ, HF_HOME=str(tmp_path / "empty_hf"), HF_HUB_OFFLINE="1")
    proc = subprocess.run(
        [
            sys.executable,
            str(REPO_ROOT / "train.py"),
            "stages=[curate,train]",
            "dataset=lerobot",
            f"dataset.datasets=[{{name: d, repo_id: test/demos, root: '{tiny_data['demos']}', source: demo}},"
            f"{{name: r, repo_id: test/rollouts, root: '{tiny_data['rollouts']}', source: rollout}}]",
            f"paths.data_dir={tmp_path / 'data'}",
            f"hydra.run.dir={tmp_path / 'run'}",
            "curation.horizon=5",
            "policy=pi05",
            "progress_bars=false",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "pi05 weights not found: 'lerobot/pi05_base'" in proc.stderr
    assert "empty_hf" in proc.stderr and "huggingface-cli download lerobot/pi05_base" in proc.stderr
    assert "Traceback" not in proc.stderr
