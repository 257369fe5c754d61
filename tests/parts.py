"""The one place that decides whether a test's real parts are here (a pytest plugin, loaded by conftest.py).

A test that needs a part carries its marker (``sim``, ``libero``, ``ray``, ``browser``, ``postgres``,
``gpu``). Before such a test runs, the part's probe is asked once per test process: when the part is
missing, the test skips with the probe's reason, except under ``CI=true``, where the missing part is a
failure named with the reason (CI machines have every part but a GPU, so ``gpu`` tests skip everywhere).
A test that uses a fixture which needs a part (``sim_env`` needs ``sim``, ``pg`` needs ``postgres``) but
lacks the marker fails and says which marker to add, so ``-m "not sim"`` can never run it by mistake.

Probes import the real package (a package that is shadowed or broken counts as missing) and, for the
renderers, render once in a child process.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SETUP = "run `make setup` (as root it installs the system packages too)"
PROBE_TIMEOUT_S = 300


def _import(module: str, fix: str) -> str | None:
    try:
        __import__(module)
    except Exception as e:  # noqa: BLE001 - any failure to import means the part is not usable here
        return f"`import {module}` fails ({type(e).__name__}: {e}): {fix}"
    return None


def _child(code: str, what: str, fix: str) -> str | None:
    """Run ``code`` in a child Python (a renderer crash stays there); None when it exits 0."""
    try:
        r = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=PROBE_TIMEOUT_S, cwd=REPO
        )
    except subprocess.TimeoutExpired:
        return f"{what}: the probe did not finish within {PROBE_TIMEOUT_S} s; {fix}"
    if r.returncode == 0:
        return None
    from sim_eval.vulkan import last_error_line

    return f"{what}: the probe failed ({last_error_line(r.stderr or r.stdout)}); {fix}"


def _sim() -> str | None:
    from sim_eval import vulkan

    return _import("mani_skill.envs", SETUP) or vulkan.vulkan_problem()


_LIBERO_PROBE = """
from sim_eval.libero.runtime import prepare
prepare()
import mujoco
ctx = mujoco.GLContext(8, 8)
ctx.make_current()
ctx.free()
import libero.libero
import lerobot.envs.libero
"""


def _libero() -> str | None:
    return _child(
        _LIBERO_PROBE,
        "LIBERO (robosuite/MuJoCo with EGL) cannot run here",
        f"{SETUP}; it installs hf-libero, its assets and Debian's EGL",
    )


def _ray() -> str | None:
    return _import("ray", f"{SETUP}; it installs the project's `ray` extra")


def _browser() -> str | None:
    missing = [p for p in ("/usr/bin/chromium", "/usr/bin/chromedriver") if not Path(p).exists()]
    if missing:
        return f"{', '.join(missing)} missing: apt-get install -y chromium chromium-driver ({SETUP})"
    return _import("selenium.webdriver", f"{SETUP}; selenium is in the `dev` extra")


def _postgres() -> str | None:
    import pg_server

    return pg_server.problem()


def _gpu() -> str | None:
    import torch

    if torch.cuda.is_available():
        return None
    return "no CUDA device here (these tests run on a GPU machine; CI machines have none)"


# marker -> (what the marker says, probe returning None or why the part is missing, required under CI)
PARTS: dict[str, tuple[str, Callable[[], str | None], bool]] = {
    "sim": ("needs the ManiSkill/SAPIEN simulator and a Vulkan driver", _sim, True),
    "libero": ("needs LIBERO (robosuite/MuJoCo with EGL) and its assets", _libero, True),
    "ray": ("needs Ray (the `ray` extra): starts a local Ray cluster", _ray, True),
    "browser": ("drives Debian's Chromium through chromedriver (Selenium)", _browser, True),
    "postgres": ("starts a throwaway PostgreSQL server (Debian's postgresql, psycopg)", _postgres, True),
    "gpu": ("needs a CUDA GPU (skips everywhere else, CI included)", _gpu, False),
}
FIXTURE_PARTS = {"sim_env": "sim", "pg": "postgres"}


@functools.cache
def problem(part: str) -> str | None:
    """Why ``part`` is missing in this process, or None (probed once per process)."""
    return PARTS[part][1]()


def in_ci() -> bool:
    return os.environ.get("CI") == "true"


def pytest_configure(config: pytest.Config) -> None:
    for name, (what, _, _) in PARTS.items():
        config.addinivalue_line("markers", f"{name}: {what}")
    config.addinivalue_line("markers", "slow: takes more than a few seconds (left out by `make test-fast`)")


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    marked = {m.name for m in item.iter_markers() if m.name in PARTS}
    for fixture, part in FIXTURE_PARTS.items():
        if fixture in getattr(item, "fixturenames", ()) and part not in marked:
            pytest.fail(
                f"{item.nodeid} uses the `{fixture}` fixture, which needs the {part} part: mark it "
                f"@pytest.mark.{part}",
                pytrace=False,
            )
    for part in sorted(marked):
        why = problem(part)
        if why is None:
            continue
        if in_ci() and PARTS[part][2]:
            pytest.fail(f"CI=true and the {part} part is missing: {why}", pytrace=False)
        pytest.skip(f"{part}: {why}")
