"""Process ids of a local Ray's actors of one class, found by their process title (``ray::<Class>``), so
a test can SIGKILL one as a lost worker would be."""

from pathlib import Path


def actor_pids(cls_name: str) -> list[int]:
    """Pids of the live processes titled ``ray::<cls_name>`` on this machine."""
    title = f"ray::{cls_name}".encode()
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if title in (d / "cmdline").read_bytes():
                    pids.append(int(d.name))
            except OSError:
                continue
    return pids
