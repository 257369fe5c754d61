"""The console commands of ``pyproject.toml``: each names a callable that exists, takes ``argv=None`` (the
console wrapper calls it with no argument) and is documented; two run for real from the venv's bin/."""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


def test_the_commands_are_the_documented_ones():
    doc = (ROOT / "docs" / "commands.md").read_text()
    assert len(SCRIPTS) >= 10
    missing = [name for name in SCRIPTS if f"`{name}" not in doc]
    assert not missing, f"commands missing from docs/commands.md: {missing}"


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_each_command_resolves_to_a_callable_without_required_arguments(name):
    module, _, attr = SCRIPTS[name].partition(":")
    fn = getattr(importlib.import_module(module), attr)
    required = [p for p in inspect.signature(fn).parameters.values() if p.default is inspect.Parameter.empty]
    assert callable(fn) and not required, f"{name}: {SCRIPTS[name]} needs {required}"


def _bin(name: str) -> Path:
    path = Path(sys.executable).parent / name
    if not path.is_file():
        pytest.fail(f"{path} is not installed: run `make setup` (it reinstalls when pyproject.toml changes)")
    return path


def test_ars_trials_prints_its_usage():
    r = subprocess.run([_bin("ars-trials")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "session" in r.stdout, r.stdout + r.stderr


def test_ars_train_refuses_a_bad_value_with_one_line(tmp_path):
    r = subprocess.run(
        [_bin("ars-train"), f"hydra.run.dir={tmp_path}", "eval.workers=0"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Traceback" not in r.stderr and "error: eval.workers must be >= 1" in r.stderr, r.stderr
