"""Shared fixtures: tiny LeRobot datasets made once per test session (no simulator). Whether a test's real
parts (simulators, Ray, browser, PostgreSQL, GPU) are here is decided by the ``parts`` plugin."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
os.environ.setdefault("SVT_LOG", "1")  # the AV1 encoder's banner on every episode is noise
# Ray runs its workers at nice 15: beside other load on a 2-core machine the test's actors then starve for
# minutes. Every local Ray a test starts (in this process or a child) inherits this.
os.environ.setdefault("RAY_worker_niceness", "0")

from factories import TASK_A, TASK_B, make_dataset  # noqa: E402
from parts import pytest_configure, pytest_runtest_setup  # noqa: E402, F401 - the parts plugin's hooks


@pytest.fixture(scope="session")
def tiny_data(tmp_path_factory) -> dict[str, Path]:
    """Two datasets: ``demos`` (2 successful episodes) and ``rollouts`` (success, failure, and a 4-frame
    episode shorter than the horizon used in the tests). Read-only: copy before tampering."""
    root = tmp_path_factory.mktemp("tiny_data")
    demos = make_dataset(
        root / "demos", [dict(n=24, task=TASK_A), dict(n=20, task=TASK_B)], repo_id="test/demos"
    )
    rollouts = make_dataset(
        root / "rollouts",
        [
            dict(n=30, task=TASK_A),
            dict(n=26, task=TASK_B, success=False),
            dict(n=4, task=TASK_A, success=False),
        ],
        repo_id="test/rollouts",
    )
    return {"demos": demos, "rollouts": rollouts}


@pytest.fixture
def rollouts_copy(tiny_data, tmp_path) -> Path:
    """A writable copy of the rollouts dataset, for tests that corrupt it."""
    dst = tmp_path / "rollouts"
    shutil.copytree(tiny_data["rollouts"], dst)
    return dst
