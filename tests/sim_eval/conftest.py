"""Simulator fixtures: one shared ArsPickPlace env per test session (each new SAPIEN process pays
seconds of shader warm-up). Without a working Vulkan driver simulator tests skip, except under
``CI=true``, where a missing driver is a failure."""

from __future__ import annotations

import os
from collections.abc import Callable

import pytest

from sim_eval import vulkan

SIM_IMAGE_SIZE = 64


def require_renderer() -> None:
    """Skip (or, with ``CI=true``, fail) the calling test when SAPIEN cannot render here."""
    problem = vulkan.vulkan_problem()
    if problem is None:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true and the simulator cannot run: {problem}", pytrace=False)
    pytest.skip(problem)


@pytest.fixture
def renderer_check() -> Callable[[], None]:
    """The skip-or-fail policy itself, for tests of it."""
    return require_renderer


@pytest.fixture(scope="session")
def renderer() -> None:
    """Depend on this to skip (fail in CI) without a renderer."""
    require_renderer()


@pytest.fixture(scope="session")
def sim_env(renderer):
    """A ``make_env(64)`` ArsPickPlace env shared by all simulator tests."""
    from sim_eval.maniskill.scene import make_env

    env = make_env(SIM_IMAGE_SIZE)
    yield env
    env.close()
