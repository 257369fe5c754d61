"""Per-episode leases so several processes or machines can score one dataset without scoring an episode
twice. A lease is a small file created exclusively (``O_EXCL``) next to the score cache; its owner renews
it (a heartbeat touches its mtime) while scoring and deletes it when the score is written. A lease is
stale, and may be taken over, when its owner ran on this host and that process is gone (checked at once,
so a restart after a crash resumes immediately), or when it was not renewed for ``ttl_s`` seconds (an
owner on another host: its death cannot be seen from here). Every takeover is logged as a warning naming
the episode, the previous owner and why its lease was stale. :meth:`Leases.sweep` removes stale leases and
empty folders at the end of a batch, so none are left behind.

Needed when independent processes or machines score one dataset (several ``python -m ars.score`` on a
shared filesystem). Under ``curation.executor=ray`` episodes are sharded by Ray, so no two workers share
one; the leases then only keep a Ray run apart from a local run on the same data.

Works on any filesystem with atomic exclusive create (local disks, NFSv3+). Taking over a stale lease
writes the new owner and reads it back; of two workers racing for the same stale lease the one whose
name is read back wins, the other skips the episode.
"""

from __future__ import annotations

import logging
import os
import socket
import time
import uuid
from pathlib import Path

log = logging.getLogger(__name__)


def worker_id() -> str:
    """``host:pid:nonce``: who holds a lease (the pid lets a worker on the same host see its death)."""
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


def dead_on_this_host(owner: str | None) -> bool:
    """True when ``owner`` (a :func:`worker_id`) names a process of this host that no longer exists."""
    host, _, rest = (owner or "").partition(":")
    pid_text = rest.partition(":")[0]
    if host != socket.gethostname() or not pid_text.isdigit():
        return False
    try:
        os.kill(int(pid_text), 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # alive, owned by another user
        return False
    return False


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
        return self._why_stale(p) is not None

    def _why_stale(self, p: Path) -> str | None:
        """Why the lease at ``p`` may be taken over (its owner's process on this host is gone, or it was not
        renewed within ``ttl_s``), or None while its owner may still be alive."""
        try:
            age = time.time() - p.stat().st_mtime
        except FileNotFoundError:
            return "the lease file was removed meanwhile"
        if dead_on_this_host(self._owner_of(p)):
            return "its process on this host is gone"
        if age > self.ttl_s:
            return f"not renewed for {age:.0f} s (ttl {self.ttl_s:g} s)"
        return None

    def acquire(self, dataset: str, local_index: int) -> bool:
        """True when this worker now holds the episode's lease."""
        p = self.path(dataset, local_index)
        try:
            fd = self._create(p)
        except FileExistsError:
            previous = self._owner_of(p)
            why = self._why_stale(p)
            if why is None:
                return previous == self.owner
            tmp = p.with_name(f"{p.name}.{uuid.uuid4().hex[:8]}")
            tmp.write_text(self.owner)
            os.replace(tmp, p)  # take over a dead worker's lease
            time.sleep(0.05)
            if self._owner_of(p) != self.owner:
                return False
            log.warning(
                "took over the lease of episode %s/%06d from %s: %s", dataset, local_index, previous, why
            )
        else:
            with os.fdopen(fd, "w") as f:
                f.write(self.owner)
        self.held.add(p)
        return True

    @staticmethod
    def _create(p: Path) -> int:
        for _ in range(3):  # another worker's sweep may remove the empty folder between mkdir and open
            p.parent.mkdir(parents=True, exist_ok=True)
            try:
                return os.open(p, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileNotFoundError:
                continue
        return os.open(p, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)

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

    def sweep(self) -> int:
        """Delete stale leases (dead owners), leases of this owner that this worker no longer holds (left by
        an earlier life of the same owner, e.g. a restarted Ray shard killed after writing a score, before
        releasing its lease) and empty folders; live workers' leases stay. Returns the number of lease files
        removed."""
        if not self.folder.is_dir():
            return 0
        removed = 0
        for p in self.folder.glob("*/*.lease*"):
            if p not in self.held and (self.stale(p) or self._owner_of(p) == self.owner):
                p.unlink(missing_ok=True)
                removed += 1
        for d in [*self.folder.glob("*"), self.folder]:
            try:
                d.rmdir()  # only empty folders go; a folder a live worker uses stays
            except OSError:
                pass
        return removed
