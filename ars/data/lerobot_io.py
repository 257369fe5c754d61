"""LeRobot datasets opened as :class:`~ars.data.trajectory.Trajectory` objects.

This is the ars package's only lerobot import.

Several datasets may be configured (e.g. one of demos, one of rollouts); their episodes get a global index
in config order, as LeRobot's multi-dataset does. Video is decoded with PyAV (no system FFmpeg needed),
only the frames asked for (:mod:`ars.data.video_decoder`), from files kept open in a small pool.
Older datasets (v2.1) are converted with LeRobot's own converter:
``python -m lerobot.scripts.convert_dataset_v21_to_v30 --repo-id=...``.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ars.data.dataset_info import read_info
from ars.data.trajectory import EpisodeKey, Trajectory, TrajectoryError
from ars.data.video_pool import VideoPool

SOURCES = ("demo", "rollout", "table")
OUTCOME_KINDS = ("none", "feature", "table")


@dataclass(frozen=True)
class DatasetSpec:
    """One configured dataset. ``source`` demo|rollout applies to all its episodes; ``table`` reads a
    per-episode ``source`` column from the outcome/episode table."""

    name: str
    repo_id: str
    root: Path
    source: str = "rollout"

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise TrajectoryError(f"dataset {self.name}: source={self.source!r}; choose one of {SOURCES}")


@dataclass(frozen=True)
class OutcomeSpec:
    """Where success/failure labels come from.

    kind: ``none``; ``feature`` (a per-frame feature, e.g. ``next.success``; the episode's label is its
    value at the last frame > 0.5); ``table`` (a per-episode parquet or CSV with ``episode_index`` and
    ``column`` holding success|failure or a boolean; a relative path is relative to the dataset root).
    One table shared by several datasets needs a ``dataset`` column naming the dataset of each row.
    A demo dataset without a table has no labels (demos need none).
    """

    kind: str = "feature"
    feature: str = "next.success"
    table: str = "ars_episodes.parquet"
    column: str = "outcome"

    def __post_init__(self) -> None:
        if self.kind not in OUTCOME_KINDS:
            raise TrajectoryError(f"dataset.outcome.kind={self.kind!r}; choose one of {OUTCOME_KINDS}")


def _label(value: object, where: str) -> bool | None:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return None
    if isinstance(value, str):
        low = value.strip().lower()
        if low in ("success", "true", "1"):
            return True
        if low in ("failure", "fail", "false", "0"):
            return False
        raise TrajectoryError(f"{where}: outcome {value!r} is not success/failure")
    return bool(value)


class LeRobotEpisodes:
    """The episodes of one LeRobot dataset."""

    def __init__(self, spec: DatasetSpec, camera: str, outcome: OutcomeSpec, offset: int = 0):
        from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        self.spec, self.camera, self.outcome, self.offset = spec, camera, outcome, offset
        root = Path(spec.root)
        info = read_info(root)
        if info is None:
            raise TrajectoryError(
                f"dataset {spec.name}: no LeRobot dataset at {root} (meta/info.json missing). Build the "
                "embedded data with `make demo`, or point dataset.datasets[].root at a "
                "LeRobotDataset v3 folder"
            )
        version = str(info.get("codebase_version", ""))
        if not version.startswith("v3"):
            raise TrajectoryError(
                f"dataset {spec.name}: format {version or 'unknown'} at {root}; convert it with LeRobot's "
                f"converter: python -m lerobot.scripts.convert_dataset_v21_to_v30 --repo-id={spec.repo_id}"
            )
        meta = LeRobotDatasetMetadata(spec.repo_id, root=root)
        # LeRobotDataset downloads whatever is missing locally from the hub: check files first.
        for ep in range(meta.total_episodes):
            key = EpisodeKey(spec.name, ep, offset + ep)
            data = root / meta.get_data_file_path(ep)
            if not data.is_file():
                raise TrajectoryError(f"{key}: data file {data} is missing")
            for vk in meta.video_keys:
                video = root / meta.get_video_file_path(ep, vk)
                if not video.is_file():
                    raise TrajectoryError(f"{key}: video file {video} is missing")
        # A dataset recorded without rendering has no video at all: state scorers still read it, a visual
        # scorer is refused up front (``frameless``), and a frame request names the problem.
        self.frameless = not meta.video_keys
        if camera not in meta.video_keys and not self.frameless:
            raise TrajectoryError(
                f"dataset {spec.name}: camera {camera!r} is not a video feature; available: {meta.video_keys}"
            )
        self._labelled = outcome.kind != "feature" or outcome.feature in meta.features
        if not self._labelled and spec.source != "demo":
            raise TrajectoryError(
                f"dataset {spec.name}: outcome feature {outcome.feature!r} not found; features: "
                f"{sorted(meta.features)} (set dataset.outcome.kind=table or none)"
            )
        self.ds = LeRobotDataset(spec.repo_id, root=root, video_backend="pyav")
        self.fps = float(meta.fps)
        h, w = (0, 0) if self.frameless else meta.features[camera]["shape"][:2]
        self.size = (int(h), int(w))
        self.episodes = meta.episodes
        self._info_bytes = (root / "meta" / "info.json").read_bytes()
        self.videos = VideoPool()  # open video files shared by this dataset's trajectories
        self._fingerprints: dict[int, str] = {}
        self._views: dict[str | None, Any] = {}

    def __len__(self) -> int:
        return len(self.episodes)

    def episode_fingerprint(self, local: int) -> str:
        """Hash of the dataset's info, this episode's length and instruction, and its recorded per-frame
        data (state, action, labels, ...), so re-recorded data changes it. Position-dependent columns
        (global indices, file offsets) are left out: moving an episode does not rescore it. Video
        pixels are not hashed (too slow at scale); a video re-encoded under unchanged data keeps the key.
        Computed once per episode and kept (the catalog's fingerprint and each opened trajectory ask)."""
        known = self._fingerprints.get(local)
        if known is not None:
            return known
        ep = self.episodes[local]
        h = hashlib.sha256(self._info_bytes)
        h.update(json.dumps([int(ep["length"]), list(ep["tasks"] or [])]).encode())
        lo, hi = self._rows(local)
        rows = self._numpy_view(None)[lo:hi]
        for name in sorted(set(rows) - {"index", "episode_index", "task_index"}):
            arr = np.asarray(rows[name])
            h.update(name.encode())
            h.update(
                repr(arr.tolist()).encode() if arr.dtype == object else np.ascontiguousarray(arr).tobytes()
            )
        self._fingerprints[local] = h.hexdigest()[:16]
        return self._fingerprints[local]

    def key(self, local: int) -> EpisodeKey:
        return EpisodeKey(self.spec.name, local, self.offset + local)

    def _table_path(self) -> Path:
        path = Path(self.outcome.table)
        return path if path.is_absolute() else Path(self.spec.root) / path

    @cached_property
    def _table(self):
        import pandas as pd

        path = self._table_path()
        if not path.is_file():
            raise TrajectoryError(f"dataset {self.spec.name}: episode table {path} does not exist")
        df = pd.read_csv(path) if path.suffix == ".csv" else pd.read_parquet(path)
        if "episode_index" not in df.columns:
            raise TrajectoryError(f"{path}: needs an episode_index column; has {list(df.columns)}")
        if "dataset" in df.columns:
            df = df[df["dataset"].astype(str) == self.spec.name]
        if df["episode_index"].duplicated().any():
            raise TrajectoryError(
                f"{path}: repeats episode indices for dataset {self.spec.name}; a table shared by several "
                "datasets needs a 'dataset' column"
            )
        return df.set_index("episode_index")

    def _rows(self, local: int) -> tuple[int, int]:
        ep = self.episodes[local]
        return int(ep["dataset_from_index"]), int(ep["dataset_to_index"])

    def feature(self, local: int, name: str) -> np.ndarray:
        if name not in self.ds.meta.features or self.ds.meta.features[name]["dtype"] in ("video", "image"):
            raise TrajectoryError(f"{self.key(local)}: no per-frame feature {name!r} in the dataset")
        lo, hi = self._rows(local)
        # One numpy slice of the column: iterating rows formats each into torch tensors, ~10x slower.
        col = self._numpy_view(name)[lo:hi][name]
        if isinstance(col, np.ndarray) and col.dtype != object:
            return col.astype(np.float64).reshape(hi - lo, -1)
        return np.stack([np.asarray(v, dtype=np.float64).reshape(-1) for v in col])

    def _numpy_view(self, column: str | None):
        """The dataset formatted as numpy (one column, or all with None), made once: making the view costs
        ~10x a slice of it, and curation slices every episode."""
        view = self._views.get(column)
        if view is None:
            columns = None if column is None else [column]
            view = self._views[column] = self.ds.hf_dataset.with_format("numpy", columns=columns)
        return view

    def open(self, local: int) -> Trajectory:
        key = self.key(local)
        if not (0 <= local < len(self)):
            raise TrajectoryError(f"{key}: out of range; the dataset has {len(self)} episodes")
        ep = self.episodes[local]
        length = int(ep["length"])
        lo, hi = self._rows(local)
        if hi - lo != length:
            raise TrajectoryError(f"{key}: metadata says {length} frames but the data has {hi - lo} rows")
        if self.frameless:
            return self._trajectory(key, local, length, self._no_frames(key))
        t0 = float(ep[f"videos/{self.camera}/from_timestamp"])
        t1 = float(ep[f"videos/{self.camera}/to_timestamp"])
        video_frames = int(round((t1 - t0) * self.fps))
        if video_frames != length:
            raise TrajectoryError(
                f"{key}: the {self.camera} video spans {video_frames} frames but the episode has {length}"
            )
        path = Path(self.spec.root) / self.ds.meta.get_video_file_path(local, self.camera)
        _probe_video(path, key)
        return self._trajectory(key, local, length, lambda idx: self._decode(path, t0, idx, key))

    def _no_frames(self, key: EpisodeKey):
        def refuse(idx: np.ndarray) -> np.ndarray:
            raise TrajectoryError(f"{key}: {frameless_message(self.spec.name)}")

        return refuse

    def _trajectory(self, key: EpisodeKey, local: int, length: int, frames) -> Trajectory:
        ep = self.episodes[local]
        tasks = [t for t in (ep["tasks"] or []) if t and str(t).strip()]
        instruction = str(tasks[0]) if tasks else ""
        return Trajectory(
            key=key,
            n_frames=length,
            fps=self.fps,
            size=self.size,
            camera=self.camera,
            instruction=instruction,
            source=self._source(local),
            outcome=self._outcome(local),
            _frames=frames,
            _feature=lambda name: self.feature(local, name),
            fingerprint=self.episode_fingerprint(local),
        )

    def _source(self, local: int) -> str:
        if self.spec.source != "table":
            return self.spec.source
        try:
            value = str(self._table.loc[local, "source"])
        except KeyError:
            raise TrajectoryError(f"{self.key(local)}: no 'source' row/column in the episode table") from None
        if value not in ("demo", "rollout"):
            raise TrajectoryError(
                f"{self.key(local)}: source {value!r} in the episode table is not demo|rollout"
            )
        return value

    def _outcome(self, local: int) -> bool | None:
        where = str(self.key(local))
        if self.outcome.kind == "none":
            return None
        if not self._labelled:
            return None
        if self.outcome.kind == "feature":
            return bool(self.feature(local, self.outcome.feature)[-1, 0] > 0.5)
        if self.spec.source == "demo" and not self._table_path().is_file():
            return None
        table = self._table
        if self.outcome.column not in table.columns:
            raise TrajectoryError(
                f"episode table has no column {self.outcome.column!r}; has {list(table.columns)}"
            )
        if local not in table.index:
            return None
        return _label(table.loc[local, self.outcome.column], where)

    def _decode(self, path: Path, t0: float, idx: np.ndarray, key: EpisodeKey) -> np.ndarray:
        """Frames ``idx`` (original indices of the episode starting at ``t0`` s in ``path``): uint8
        (N, H, W, 3). Only the frames asked for are decoded (see :mod:`ars.data.video_decoder`)."""
        if idx.size == 0:
            return np.zeros((0, *self.size, 3), np.uint8)
        # Decode the sorted unique frames once, then put them back in the requested order.
        uniq, inverse = np.unique(idx, return_inverse=True)
        stamps = [t0 + float(i) / self.fps for i in uniq]
        try:
            with self.videos.borrow(path, self.fps) as video:
                out = video.frames_at_times(stamps)
        except Exception as e:  # noqa: BLE001 - av raises many types for bad videos
            raise TrajectoryError(f"{key}: cannot decode frames from {path}: {e}") from None
        if out.shape[0] != uniq.size:
            raise TrajectoryError(f"{key}: decoded {out.shape[0]} frames, asked for {uniq.size}")
        return out[inverse]

    def close(self) -> None:
        """Close the video files kept open between frame requests (they reopen when needed)."""
        self.videos.close()


_PROBED: dict[Path, None] = {}


def _probe_video(path: Path, key: EpisodeKey) -> None:
    """Fail early, naming the episode, on a missing or unreadable video file (header only, cached)."""
    if path in _PROBED:
        return
    if not path.is_file():
        raise TrajectoryError(f"{key}: video file {path} is missing")
    import av

    try:
        with av.open(str(path)) as c:
            if not c.streams.video:
                raise TrajectoryError(f"{key}: {path} has no video stream")
    except TrajectoryError:
        raise
    except Exception as e:  # noqa: BLE001
        raise TrajectoryError(f"{key}: video file {path} is corrupt or unreadable ({e})") from None
    _PROBED[path] = None


def frameless_message(dataset: str) -> str:
    return (
        f"dataset {dataset} was recorded without rendering (it has no video), and this scorer needs frames. "
        "For the embedded data, run it through `python train.py` (its data step renders the episodes the "
        "scorer will score, once, cached); for your own data record a camera; or use a scorer that reads "
        "no video (curation=privileged on simulator data, curation=external, curation=vanilla)"
    )


class EpisodeCatalog:
    """All configured datasets as one list of episodes with global indices."""

    def __init__(self, specs: list[DatasetSpec], camera: str, outcome: OutcomeSpec):
        names = [s.name for s in specs]
        if len(set(names)) != len(names):
            raise TrajectoryError(f"dataset names must be unique, got {names}")
        if not specs:
            raise TrajectoryError("no datasets configured (dataset.datasets is empty)")
        self.parts: list[LeRobotEpisodes] = []
        offset = 0
        for s in specs:
            part = LeRobotEpisodes(s, camera, outcome, offset)
            self.parts.append(part)
            offset += len(part)

    def keys(self) -> list[EpisodeKey]:
        return [p.key(i) for p in self.parts for i in range(len(p))]

    def require_frames(self, datasets: set[str] | None = None) -> None:
        """A TrajectoryError naming the first dataset (of ``datasets``, default all) recorded without video
        (for visual scorers)."""
        for p in self.parts:
            if p.frameless and (datasets is None or p.spec.name in datasets):
                raise TrajectoryError(frameless_message(p.spec.name))

    def part(self, key: EpisodeKey) -> LeRobotEpisodes:
        for p in self.parts:
            if p.spec.name == key.dataset:
                return p
        raise TrajectoryError(f"unknown dataset {key.dataset!r}")

    def open(self, key: EpisodeKey) -> Trajectory:
        return self.part(key).open(key.local_index)

    def source_of(self, key: EpisodeKey) -> str:
        return self.part(key)._source(key.local_index)

    def close(self) -> None:
        """Close the video files the datasets keep open (they reopen when frames are asked for)."""
        for p in self.parts:
            p.close()
