"""The scripting example of docs/python_api.md runs as written (on tiny generated benchmark data), through
the public names of ``ars`` only."""

import re
import subprocess
import sys

import pytest

from ars.common.config import REPO_ROOT


@pytest.mark.sim
@pytest.mark.slow
def test_the_scripting_example_runs(tmp_path):
    out = tmp_path / "mix"
    gen = subprocess.run(
        [sys.executable, "-m", "sim_eval.datagen.benchmark_data", f"out={out}", "rollouts=3", "experts=1",
         "dev=1", "test=1", "progress=false"],
        capture_output=True, text=True, cwd=REPO_ROOT, timeout=600,
    )  # fmt: skip
    assert gen.returncode == 0, gen.stderr[-2000:]
    page = (REPO_ROOT / "docs" / "python_api.md").read_text()
    code = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    assert 'Path("data/maniskill_mix/rollouts")' in code
    code = code.replace('Path("data/maniskill_mix/rollouts")', f"Path({str(out / 'rollouts')!r})")
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert r.returncode == 0, r.stderr[-2000:]
    ratio = float(r.stdout.strip().splitlines()[-1])
    assert 0.0 < ratio <= 1.0
