"""LeRobot's π0.5 code path on a CPU: a reduced random PI05 (TEST DOUBLE sizes, see tiny_pi05.py) with a
locally built tokenizer in a temporary HF cache: preprocessing, forward, loss, backward, optimiser
steps, checkpoint save and reload (weights and processors), action selection. Runs in a fresh process so
HF_HOME and HF_HUB_OFFLINE take effect."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from tiny_pi05 import install_tiny_tokenizer

pytestmark = pytest.mark.slow


def test_reduced_pi05_trains_saves_reloads_and_acts(tmp_path):
    install_tiny_tokenizer(tmp_path / "hf")
    env = dict(os.environ, HF_HOME=str(tmp_path / "hf"), HF_HUB_OFFLINE="1")
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).parent / "pi05_smoke.py"), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["params"] < 60_000_000
    assert all(math.isfinite(x) and x > 0 for x in result["losses"])  # finite, positive flow-matching losses
    assert result["reload_equal"] is True
    assert result["action_shape"] == [1, 7]
    assert (tmp_path / "out" / "pretrained_model" / "model.safetensors").is_file()
