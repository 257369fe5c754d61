"""Per-episode leases so several processes or machines can score one dataset without scoring an episode
twice. A lease is a small file created exclusively (``O_EXCL``) next to the score cache; its owner renews
it (a heartbeat touches its mtime) while scoring and deletes it when the score is written. A lease not
renewed for ``ttl_s`` seconds belongs to a dead worker and may be taken over.

Works on any filesystem with atomic exclusive create (local disks, NFSv3+). Taking over a stale lease
writes the new owner and reads it back; of two workers racing for the same stale lease the one whose
name is read back wins, the other skips the episode.
"""

from __future__ import annotations

import os
import socket
import time
import uuid
from pathlib import Path


def worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


class Leases:
    def __init__(self, folder: Path, ttl_s: float = 600.0, owner: str | None = None) -> None:
        self.folder = Path(folder)
        self.ttl_s = float(ttl_s)
        self.owner = owner or worker_id()
        self.held: set[Path] = set()

    def path(self, dataset: str, local_index: int) -> Path:
        return self.folder / dataset / f"{local_index:06d}.lease"

    def _owner_of(self, p: Path) -> str | None:
        try:
            return p.read_text().strip() or None
        except FileNotFoundError:
            return None

    def stale(self, p: Path) -> bool:
        try:
            return time.time() - p.stat().st_mtime > self.ttl_s
        except FileNotFoundError:
            return True

    def acquire(self, dataset: str, local_index: int) -> bool:
        """True when this worker now holds the episode's lease."""
        p = self.path(dataset, local_index)
        p.parent.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(p, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            if not self.stale(p):
                return self._owner_of(p) == self.owner
            tmp = p.with_name(f"{p.name}.{uuid.uuid4().hex[:8]}")
            tmp.write_text(self.owner)
            os.replace(tmp, p)  # take over a dead worker's lease
            time.sleep(0.05)
            if self._owner_of(p) != self.owner:
                return False
        else:
            with os.fdopen(fd, "w") as f:
                f.write(self.owner)
        self.held.add(p)
        return True

    def held_by_other(self, dataset: str, local_index: int) -> bool:
        p = self.path(dataset, local_index)
        return p.exists() and not self.stale(p) and self._owner_of(p) != self.owner

    def renew(self) -> None:
        """Heartbeat: mark every held lease as alive now."""
        for p in list(self.held):
            try:
                os.utime(p)
            except FileNotFoundError:
                self.held.discard(p)

    def release(self, dataset: str, local_index: int) -> None:
        p = self.path(dataset, local_index)
        if self._owner_of(p) == self.owner:
            p.unlink(missing_ok=True)
        self.held.discard(p)
