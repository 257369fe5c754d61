"""The rule for missing real parts (``tests/parts.py``), proved in child pytest runs: each part masked in turn
(a shadowing package that fails to import) makes its test fail under ``CI=true`` and skip with the reason
outside CI; ``gpu`` tests skip everywhere; a test that uses a part's fixture without its marker fails."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # child pytest runs
HERE = Path(__file__).resolve().parent
REPO = HERE.parent
MASKS = {  # part -> the package whose import the part's probe needs
    "sim": "sapien",
    "libero": "mujoco",
    "ray": "ray",
    "browser": "selenium",
    "postgres": "psycopg",
}
TESTS = "import pytest\n" + "".join(
    f"\n\n@pytest.mark.{part}\ndef test_needs_{part}():\n    pass\n" for part in [*MASKS, "gpu"]
)
CONFTEST = """
import pytest


@pytest.fixture
def sim_env():
    return None
"""
UNMARKED = "def test_uses_sim_env_without_its_marker(sim_env):\n    pass\n"


def _start(tmp: Path, ci: bool, parts: list[str], select: str) -> subprocess.Popen:
    """A child pytest over the cases, with the packages of ``parts`` shadowed by ones that fail to import."""
    shadow = tmp / f"shadow_{'_'.join(parts)}_{ci}"
    for package in [MASKS[p] for p in parts]:
        (shadow / package).mkdir(parents=True, exist_ok=True)
        (shadow / package / "__init__.py").write_text(f"raise ImportError('{package} masked by the test')\n")
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env.update(
        PYTHONPATH=os.pathsep.join([str(shadow), str(HERE), str(REPO)]),
        CUDA_VISIBLE_DEVICES="",  # no GPU on any machine: gpu tests must skip, even under CI=true
        PYTEST_ADDOPTS="",
        **({"CI": "true"} if ci else {}),
    )
    cmd = [sys.executable, "-m", "pytest", "-p", "parts", "-p", "no:cacheprovider", "-v", "-rA"]
    cmd += ["-c", str(tmp / "pytest.ini"), "--rootdir", str(tmp), "-k", select, str(tmp / "cases")]
    out = subprocess.PIPE
    return subprocess.Popen(cmd, cwd=tmp, env=env, stdout=out, stderr=subprocess.STDOUT, text=True)


def _outcomes(text: str) -> dict[str, str]:
    """``{test name: PASSED|FAILED|SKIPPED|ERROR}`` from pytest's ``-v`` lines (a failure in setup, where the
    parts plugin decides, reads ERROR)."""
    return dict((m[0], m[1]) for m in re.findall(r"::(\w+) (PASSED|FAILED|SKIPPED|ERROR)", text))


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[tuple[str, bool], str]:
    """Child pytest runs, all started at once: each part masked alone under CI=true, and all masked outside
    CI; each run selects the masked part's test and the gpu test."""
    tmp = tmp_path_factory.mktemp("parts")
    (tmp / "pytest.ini").write_text("[pytest]\n")
    (tmp / "cases").mkdir()
    (tmp / "cases" / "test_cases.py").write_text(TESTS)
    (tmp / "cases" / "conftest.py").write_text(CONFTEST)
    (tmp / "cases" / "test_unmarked.py").write_text(UNMARKED)
    select = "test_needs_{} or test_needs_gpu"
    procs = {(part, True): _start(tmp, True, [part], select.format(part)) for part in MASKS}
    procs["all", False] = _start(tmp, False, list(MASKS), "needs or unmarked")
    return {key: p.communicate(timeout=600)[0] for key, p in procs.items()}


@pytest.mark.parametrize("part", list(MASKS))
def test_a_missing_part_fails_by_name_under_ci(runs, part):
    text = runs[part, True]
    got = _outcomes(text)
    assert got.get(f"test_needs_{part}") == "ERROR", text[-3000:]  # fails in setup, before the body
    assert f"CI=true and the {part} part is missing" in text and f"{MASKS[part]} masked by the test" in text
    assert got.get("test_needs_gpu") == "SKIPPED" and "no CUDA device here" in text, text[-3000:]


def test_outside_ci_missing_parts_skip_with_their_reason_and_unmarked_fixture_use_fails(runs):
    text = runs["all", False]
    got = _outcomes(text)
    for part, package in MASKS.items():
        assert got.get(f"test_needs_{part}") == "SKIPPED", text[-3000:]
        assert f"{package} masked by the test" in text
    assert got.get("test_needs_gpu") == "SKIPPED"
    assert got.get("test_uses_sim_env_without_its_marker") == "ERROR"
    assert "mark it @pytest.mark.sim" in text
