"""The operator's terminal: line prompts that can be cut short by an event (a telemetry timeout).

Reads the input file descriptor itself (``select`` + ``os.read``) rather than through ``input()``, so a
prompt can stop waiting when the monitor fires and no typed-ahead line is lost in a Python buffer.
"""

from __future__ import annotations

import os
import select
import sys
import threading
from typing import TextIO


class Console:
    def __init__(self, fd: int | None = None, out: TextIO | None = None, poll_s: float = 0.05):
        self.fd = sys.stdin.fileno() if fd is None else fd
        self.out = out or sys.stdout
        self.poll_s = poll_s
        self._buf = b""

    def say(self, text: str = "") -> None:
        self.out.write(text + "\n")
        self.out.flush()

    def _take_line(self) -> str | None:
        if b"\n" not in self._buf:
            return None
        line, self._buf = self._buf.split(b"\n", 1)
        return line.decode("utf-8", errors="replace").rstrip("\r")

    def ask(self, prompt: str, interrupt: threading.Event | None = None) -> str | None:
        """Show ``prompt`` and return the next line (stripped); None if ``interrupt`` was set first.
        Raises EOFError when the input is closed (Ctrl-D)."""
        self.out.write(prompt)
        self.out.flush()
        while True:
            line = self._take_line()
            if line is not None:
                return line.strip()
            if interrupt is not None and interrupt.is_set():
                self.out.write("\n")
                return None
            ready, _, _ = select.select([self.fd], [], [], self.poll_s)
            if not ready:
                continue
            chunk = os.read(self.fd, 4096)
            if not chunk:
                if self._buf:
                    rest, self._buf = self._buf, b""
                    return rest.decode("utf-8", errors="replace").strip()
                raise EOFError
            self._buf += chunk

    def discard_typeahead(self) -> None:
        """Drop a half-typed verdict so it cannot answer the next prompt."""
        self._buf = b""
        if os.isatty(self.fd):
            import termios

            termios.tcflush(self.fd, termios.TCIFLUSH)
