"""Simulator fixtures: one shared ArsPickPlace env per test session (each new SAPIEN process pays
seconds of shader warm-up). Tests that use it carry the ``sim`` marker; whether SAPIEN can render here is
decided by the ``parts`` plugin (``tests/parts.py``)."""

from __future__ import annotations

import pytest

SIM_IMAGE_SIZE = 64


@pytest.fixture(scope="session")
def sim_env():
    """A ``make_env(64)`` ArsPickPlace env shared by all simulator tests."""
    from sim_eval.maniskill.scene import make_env

    env = make_env(SIM_IMAGE_SIZE)
    yield env
    env.close()
