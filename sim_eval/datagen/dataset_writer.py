"""A new, empty LeRobotDataset v3 at a folder, created the way every writer here needs it (simulator-free)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any


def create_dataset(root: Path, repo_id: str, fps: int, features: dict[str, dict]) -> Any:
    """``LeRobotDataset.create`` at ``root`` (anything there, e.g. a partial earlier write, is deleted
    first) with video frames streamed to the encoder and the pyav backend; encoder chatter silenced."""
    import av.logging
    import datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    os.environ.setdefault("SVT_LOG", "1")  # libsvtav1 prints its whole config per video otherwise
    datasets.disable_progress_bars()  # one "Map" bar per episode otherwise; the writers show their own
    av.logging.set_level(av.logging.ERROR)  # and one FFmpeg "second pass" line per video
    # ... which LeRobot's streaming encoder brings back (it restores FFmpeg's own log callback after each
    # video): FFmpeg's own threshold holds for that callback too
    av.logging.set_libav_level(av.logging.ERROR)
    root = Path(root)
    if root.exists():
        shutil.rmtree(root)
    root.parent.mkdir(parents=True, exist_ok=True)
    # Streaming encoding feeds frames straight to the encoder instead of writing PNGs first: same
    # videos, about half the write time.
    return LeRobotDataset.create(
        repo_id,
        fps=fps,
        features=features,
        root=root,
        use_videos=True,
        streaming_encoding=True,
        video_backend="pyav",  # no system FFmpeg for torchcodec; avoids its import traceback
    )
