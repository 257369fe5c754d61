"""Named hold points: a process can be stopped at a known point of its work, so that whoever interrupts,
kills or watches it (a test, or a person reproducing a crash) acts on a state the process has reported,
never on "it will still be running by then".

Off unless ``ARS_HOLD_DIR`` names a folder: then :func:`hold_point` costs one ``stat`` of
``<dir>/<name>.hold``. When that file exists (it is *armed*), the point lets ``N`` passes through in each
process (``N`` = the file's text, an integer, 0 when empty) and holds every later one: it writes
``<dir>/<name>.<pid>.<n>.reached`` (JSON: name, pid, pass number, time) atomically, then waits until the
``.hold`` file is removed (*released*), or for at most ``MAX_HOLD_S`` seconds, after which it goes on, so a
forgotten hold never hangs a run for good. Held points write nothing else and change no result.

The points in the code (each after a result has been written atomically):
``libero.rollout_written`` (a LIBERO rollout's result file) and ``scoring.episode_written`` (an
episode's score in the score cache).
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

ENV = "ARS_HOLD_DIR"
MAX_HOLD_S = 900.0
POLL_S = 0.05

_passes: dict[str, int] = {}
_lock = threading.Lock()


def hold_point(name: str) -> None:
    """Hold here while ``<ARS_HOLD_DIR>/<name>.hold`` is armed (see the module docstring); else return."""
    folder = os.environ.get(ENV)
    if not folder:
        return
    gate = Path(folder) / f"{name}.hold"
    try:
        text = gate.read_text().strip()
    except FileNotFoundError:
        return
    let_through = int(text) if text.isdigit() else 0
    with _lock:
        n = _passes[name] = _passes.get(name, 0) + 1
    if n <= let_through:
        return
    from ars.common import atomic

    pid = os.getpid()
    atomic.write_json(
        Path(folder) / f"{name}.{pid}.{n}.reached", {"name": name, "pid": pid, "n": n, "time": time.time()}
    )
    deadline = time.monotonic() + MAX_HOLD_S
    while gate.exists() and time.monotonic() < deadline:
        time.sleep(POLL_S)
