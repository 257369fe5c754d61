"""π0.5 through the train and evaluate stages: a reduced random PI05 (TEST DOUBLE sizes, see
tests/policy/tiny_pi05.py) trains two steps on kept chunks with images, resumes, and is rolled out with
camera input in the ManiSkill scene. Also: a missing pretrained π0.5 fails with where it looked and how
to provide the weights."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from factories import datasets_override

from ars.common.config import REPO_ROOT

POLICY_TESTS = Path(__file__).parent.parent / "policy"
sys.path.insert(0, str(POLICY_TESTS))
from tiny_pi05 import run_script  # noqa: E402

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def test_reduced_pi05_trains_resumes_and_is_evaluated(tmp_path):
    r = run_script(POLICY_TESTS / "pi05_chain_smoke.py", tmp_path)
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
            datasets_override(tiny_data["demos"], tiny_data["rollouts"], names=("d", "r")),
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
