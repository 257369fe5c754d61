"""Synchronising a test with a process it interrupts, kills or watches, on states the process reports (a file
it writes, a hold point it reached: ``ars/common/hold.py``), never on elapsed time. Every wait is bounded,
and a failed wait says what was awaited and shows the tail of the process's log."""

from __future__ import annotations

import json
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ars.common.hold import ENV

WAIT_S = 600.0  # a bound for failures only: a healthy wait returns as soon as the state is reported


def tail(log: Path | str | None, n: int = 4000) -> str:
    """The last ``n`` characters of a log file (or of a text), for failure messages."""
    if log is None:
        return "(no log)"
    if isinstance(log, Path):
        return log.read_text(errors="replace")[-n:] if log.is_file() else f"({log} was not written)"
    return log[-n:]


def wait_for(
    what: str,
    cond: Callable[[], Any],
    proc: subprocess.Popen | None = None,
    log: Path | Callable[[], str] | None = None,
    timeout: float = WAIT_S,
    poll_s: float = 0.05,
) -> Any:
    """``cond()``'s first truthy value. Fails when ``proc`` exits first or after ``timeout`` seconds, with
    ``what`` and the tail of ``log`` (a file, or a function returning the output so far)."""
    deadline = time.monotonic() + timeout
    while True:
        value = cond()
        if value:
            return value
        ended = proc is not None and proc.poll() is not None
        if ended or time.monotonic() > deadline:
            value = cond()  # the state may have been reported just before the process ended
            if value:
                return value
            why = f"the process exited with {proc.returncode}" if ended else f"{timeout:.0f} s passed"
            text = log() if callable(log) else tail(log)
            raise AssertionError(f"waited for {what}, but {why}; log tail:\n{text}")
        time.sleep(poll_s)


class Holds:
    """Hold points (``ars.common.hold``) of the processes started with :attr:`env` in their environment."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.env = {ENV: str(self.folder)}

    def arm(self, name: str, let_through: int = 0) -> None:
        """Each process lets ``let_through`` passes of ``name`` go, then holds at every later one."""
        (self.folder / f"{name}.hold").write_text(str(let_through))

    def release(self, name: str) -> None:
        (self.folder / f"{name}.hold").unlink(missing_ok=True)

    def reached(self, name: str) -> list[dict]:
        """The passes held so far (``{"name", "pid", "n", "time"}``), oldest first."""
        out = [json.loads(p.read_text()) for p in self.folder.glob(f"{name}.*.reached")]
        return sorted(out, key=lambda r: r["time"])

    def forget(self, name: str) -> None:
        """Remove the reports of ``name`` (before arming it again for new processes)."""
        for p in self.folder.glob(f"{name}.*.reached"):
            p.unlink()
