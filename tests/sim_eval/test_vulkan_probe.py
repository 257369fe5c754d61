"""The Vulkan probe's message (no simulator needed); the skip / fail policy is tests/test_parts.py's."""

from __future__ import annotations

import subprocess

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
