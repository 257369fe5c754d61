"""A LeRobot dataset this project did not make: a lab's own recording, written with LeRobot's API only.

It shares nothing with the embedded scene: two cameras (``observation.images.wrist``, ``.top``) of a
non-square size (48 x 64, H x W), 15 fps, a 7-D state and a 7-D action, one instruction per episode
("fasten screw 1", "fasten screw 2", ...), no ``next.success`` and no ``privileged.*`` features.
Outcomes come from a separate CSV (:func:`write_outcomes_csv`), as a lab would keep them. Frames are a
moving square over a gradient (different per camera), deterministic from the seed. Nothing here uses
the project's own writers (``sim_eval/datagen/dataset_writer.py``), so a reader that silently relies on them
fails on this data.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

CAMERAS = ("observation.images.wrist", "observation.images.top")
HEIGHT, WIDTH = 48, 64
FPS = 15
STATE_DIM = ACTION_DIM = 7
SQUARE = 10  # side of the moving square, pixels


def features() -> dict:
    f = {
        cam: {"dtype": "video", "shape": (HEIGHT, WIDTH, 3), "names": ["height", "width", "channels"]}
        for cam in CAMERAS
    }
    f["observation.state"] = {"dtype": "float32", "shape": (STATE_DIM,), "names": None}
    f["action"] = {"dtype": "float32", "shape": (ACTION_DIM,), "names": None}
    return f


def frame(camera: int, i: int, n: int, rng_offset: np.ndarray) -> np.ndarray:
    """A horizontal/vertical gradient with a bright square that moves across it over the episode."""
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH]
    img = np.empty((HEIGHT, WIDTH, 3), np.uint8)
    img[..., 0] = (xs * 255 // (WIDTH - 1)).astype(np.uint8)
    img[..., 1] = (ys * 255 // (HEIGHT - 1)).astype(np.uint8)
    img[..., 2] = 60 + 80 * camera
    s = i / max(n - 1, 1)
    y0 = int(rng_offset[0] + s * (HEIGHT - SQUARE - rng_offset[0])) if camera else int(rng_offset[0])
    x0 = int(rng_offset[1] + s * (WIDTH - SQUARE - rng_offset[1]))
    img[y0 : y0 + SQUARE, x0 : x0 + SQUARE] = (255, 255, 255) if camera else (20, 20, 20)
    return img


def make_foreign_dataset(
    root: Path, name: str, n_episodes: int, source: str, seed: int, frames: tuple[int, int] = (12, 20)
) -> Path:
    """Write ``n_episodes`` episodes (``frames`` = (fewest, most) frames each) at ``root`` as
    ``lab/<name>``; returns ``root``.

    ``source`` (demo|rollout) only shapes the recorded motion (rollouts are noisier); the dataset itself
    records no source, as a lab's dataset would not.
    """
    import av.logging
    import datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    if source not in ("demo", "rollout"):
        raise ValueError(f"source={source!r}; choose demo or rollout")
    os.environ.setdefault("SVT_LOG", "1")
    datasets.disable_progress_bars()
    av.logging.set_level(av.logging.ERROR)
    rng = np.random.default_rng(seed)
    ds = LeRobotDataset.create(
        f"lab/{name}", fps=FPS, features=features(), root=root, use_videos=True, video_backend="pyav"
    )
    noise = 0.05 if source == "demo" else 0.3
    for ep in range(n_episodes):
        n = int(rng.integers(frames[0], frames[1] + 1))
        offset = rng.integers(0, [HEIGHT - SQUARE, WIDTH - SQUARE]) // 2
        t = np.linspace(0.0, 1.0, n, dtype=np.float32)[:, None]
        goal = rng.uniform(-1, 1, STATE_DIM).astype(np.float32)
        state = t * goal + noise * rng.standard_normal((n, STATE_DIM)).astype(np.float32)
        action = np.vstack([state[1:], state[-1:]]).astype(np.float32)
        for i in range(n):
            ds.add_frame(
                {
                    **{cam: frame(c, i, n, offset) for c, cam in enumerate(CAMERAS)},
                    "observation.state": state[i],
                    "action": action[i],
                    "task": f"fasten screw {ep + 1}",
                }
            )
        ds.save_episode(parallel_encoding=False)
    ds.finalize()
    return Path(root)


def write_outcomes_csv(path: Path, outcomes: dict[int, str]) -> Path:
    """The lab's outcome sheet: ``episode_index,outcome`` with success|failure per episode."""
    bad = {k: v for k, v in outcomes.items() if v not in ("success", "failure")}
    if bad:
        raise ValueError(f"outcomes must be success or failure, got {bad}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["episode_index", "outcome"])
        for ep in sorted(outcomes):
            w.writerow([ep, outcomes[ep]])
    return path
