"""Can SAPIEN (ManiSkill's renderer) render here? A cached probe run in a child process.

The probe creates a CPU render device and takes one 8x8 picture, so a driver that loads but
cannot render is caught too; running it in a subprocess keeps a driver crash away from the
caller. It costs a few seconds (shader compilation) once per process.
"""

from __future__ import annotations

import functools
import shutil
import subprocess
import sys

PROBE_TIMEOUT_S = 180

_PROBE = """
import sapien
system = sapien.render.RenderSystem(sapien.Device("cpu"))
scene = sapien.Scene([sapien.physx.PhysxCpuSystem(), system])
camera = scene.add_camera("probe", 8, 8, 1.0, 0.01, 10.0)
scene.update_render()
camera.take_picture()
assert camera.get_picture("Color").shape[:2] == (8, 8)
"""

_HOW_TO_FIX = (
    "On a machine without a GPU SAPIEN needs Mesa's lavapipe Vulkan driver, Mesa 24.3 or newer "
    "(Debian 12's own Mesa 22.3 is too old). On Debian 12 (bookworm): add an apt source with "
    "'Suites: bookworm-backports' (copy the first stanza of /etc/apt/sources.list.d/debian.sources) "
    "and run 'apt-get update && apt-get install -y -t bookworm-backports mesa-vulkan-drivers'; on "
    "Debian 13 'apt-get install -y mesa-vulkan-drivers' is enough; or run 'make setup' as root, which "
    "does this. A driver unpacked elsewhere needs VK_ICD_FILENAMES set to its lvp_icd JSON file "
    "(with an absolute library path)."
)


def _installed_mesa() -> str | None:
    if shutil.which("dpkg-query") is None:
        return None
    try:
        out = subprocess.run(
            ["dpkg-query", "-W", "-f=${Version}", "mesa-vulkan-drivers"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() or None


def last_error_line(text: str) -> str:
    """The last line of a child's output that mentions an error (else its last line), at most 300 chars."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    errors = [ln for ln in lines if "Error" in ln or "error" in ln]
    return (errors or lines or ["no output"])[-1][:300]


@functools.cache
def vulkan_problem() -> str | None:
    """None when SAPIEN can create a render device and render; else a one-paragraph explanation."""
    try:
        result = subprocess.run(
            [sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=PROBE_TIMEOUT_S
        )
    except subprocess.TimeoutExpired:
        reason = f"the render probe did not finish within {PROBE_TIMEOUT_S} s"
    else:
        if result.returncode == 0:
            return None
        reason = f"the render probe failed (exit code {result.returncode}): {last_error_line(result.stderr)}"
    mesa = _installed_mesa()
    found = (
        f" Installed mesa-vulkan-drivers: {mesa}." if mesa else " No mesa-vulkan-drivers package was found."
    )
    return f"SAPIEN cannot render on this machine: {reason}.{found} {_HOW_TO_FIX}"
