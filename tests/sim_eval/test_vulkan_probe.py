"""The Vulkan probe's message and the simulator tests' skip / fail policy (no simulator needed)."""

from __future__ import annotations

import subprocess
from collections.abc import Callable

import pytest

from sim_eval import vulkan


def _failing_run(*args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.CompletedProcess(
        args=args,
        returncode=1,
        stdout="",
        stderr="RuntimeError: vk::createInstanceUnique: ErrorIncompatibleDriver",
    )


def test_probe_failure_explains_how_to_install_the_driver(monkeypatch: pytest.MonkeyPatch) -> None:
    vulkan.vulkan_problem.cache_clear()
    monkeypatch.setattr(vulkan.subprocess, "run", _failing_run)
    try:
        message = vulkan.vulkan_problem()
    finally:
        vulkan.vulkan_problem.cache_clear()
    assert message is not None and "\n" not in message
    assert "ErrorIncompatibleDriver" in message
    assert "bookworm-backports" in message and "mesa-vulkan-drivers" in message and "make setup" in message


def test_missing_renderer_skips_locally_and_fails_in_ci(
    monkeypatch: pytest.MonkeyPatch, renderer_check: Callable[[], None]
) -> None:
    monkeypatch.setattr(vulkan, "vulkan_problem", lambda: "no Vulkan driver here")
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no Vulkan driver here"):
        renderer_check()
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="no Vulkan driver here"):
        renderer_check()
    monkeypatch.setattr(vulkan, "vulkan_problem", lambda: None)
    renderer_check()  # a working renderer: neither skip nor fail
