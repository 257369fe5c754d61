"""LeRobot's π0.5 code path on a CPU: a reduced random PI05 (TEST DOUBLE sizes, see tiny_pi05.py) with a
locally built tokenizer in a temporary HF cache: preprocessing, forward, loss, backward, optimiser
steps, checkpoint save and reload (weights and processors), action selection. Runs in a fresh process so
HF_HOME and HF_HUB_OFFLINE take effect."""

import math
from pathlib import Path

import pytest
from tiny_pi05 import run_script

pytestmark = pytest.mark.slow


def test_reduced_pi05_trains_saves_reloads_and_acts(tmp_path):
    result = run_script(Path(__file__).parent / "pi05_smoke.py", tmp_path, timeout=600)
    assert result["params"] < 60_000_000
    assert all(math.isfinite(x) and x > 0 for x in result["losses"])  # finite, positive flow-matching losses
    assert result["reload_equal"] is True
    assert result["action_shape"] == [1, 7]
    assert (tmp_path / "out" / "pretrained_model" / "model.safetensors").is_file()
