"""Chunk samples for image-input policies (ACT, π0.5), read through LeRobot's dataset with delta timestamps.

For a kept chunk starting at t: every configured camera's frame o_t as float32 (3, H, W) in [0, 1]
(LeRobot's dataset item format), ``observation.state`` at t, the instruction, and ``action`` (H, d_a) =
a_{t:t+H-1} with LeRobot's ``action_is_pad`` past the episode end. Statistics are LeRobot's (with the
quantiles π0.5 normalises with), aggregated over the configured datasets.

Which cameras: ``policy.cameras`` resolved against the dataset's own features by
:func:`resolve_cameras` (null: the scorer camera ``dataset.camera``; ``all``: every camera the dataset
has; or a list of camera keys). Nothing assumes a camera name, an image size or an fps.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from policy.build import PolicyConfigError
from policy.chunk_pools import ChunkRef

Features = Mapping[str, Mapping[str, Any]]  # feature name -> {"dtype": ..., "shape": [...]} (meta/info.json)
ALL = "all"


def video_keys(feats: Features) -> list[str]:
    """The cameras of a dataset: its video (or image) features, sorted."""
    return sorted(k for k, v in feats.items() if v.get("dtype") in ("video", "image"))


def check_setting(setting: Any) -> None:
    """Refuse a ``policy.cameras`` that is not null, ``all``, a camera key or a non-empty list of them."""
    if setting is None or isinstance(setting, str):
        if isinstance(setting, str) and not setting.strip():
            raise PolicyConfigError(
                "policy.cameras is an empty string; use null, all or a list of camera keys"
            )
        return
    if not isinstance(setting, Mapping) and hasattr(setting, "__iter__"):  # a list, tuple or ListConfig
        cams = list(setting)
        if not cams or not all(isinstance(c, str) and c.strip() for c in cams):
            raise PolicyConfigError(
                f"policy.cameras={cams!r}: a list needs one or more camera keys (strings); or use null "
                "(dataset.camera) or all (every camera of the dataset)"
            )
        if len(set(cams)) != len(cams):
            raise PolicyConfigError(f"policy.cameras={cams!r} names a camera twice")
        return
    raise PolicyConfigError(
        f"policy.cameras={setting!r}: use null (dataset.camera), all (every camera) or a list of camera keys"
    )


def resolve_cameras(setting: Any, default_camera: str, feats: Features) -> list[str]:
    """The cameras an image policy reads from a dataset with features ``feats``: ``[default_camera]`` for
    null, every camera for ``all``, else the keys given (a single key is a one-camera list). Listed keys
    are not checked against ``feats`` here (see :func:`check_cameras`)."""
    check_setting(setting)
    if setting is None:
        return [default_camera]
    if setting == ALL:
        cams = video_keys(feats)
        if not cams:
            raise PolicyConfigError(
                "policy.cameras=all but the dataset has no camera (no video feature); its features: "
                f"{', '.join(sorted(feats))}"
            )
        return cams
    if isinstance(setting, str):
        return [setting]
    return [str(c) for c in setting]


def cameras_for(setting: Any, default_camera: str, feats: Mapping[str, Features]) -> list[str]:
    """One camera list for every dataset trained on together (``all`` must mean the same everywhere)."""
    if not feats:
        return resolve_cameras(setting, default_camera, {})
    per = {name: resolve_cameras(setting, default_camera, f) for name, f in feats.items()}
    lists = {tuple(v) for v in per.values()}
    if len(lists) > 1:
        raise PolicyConfigError(
            f"policy.cameras={setting} resolves differently per dataset: {per}; list the cameras they share "
            "(policy.cameras=[...])"
        )
    return list(next(iter(lists)))


def check_cameras(cameras: Sequence[str], feats: Mapping[str, Features]) -> None:
    """Every dataset has every camera as a video feature, each camera with one shape across datasets."""
    shapes: dict[str, dict[str, tuple]] = {}
    for name, f in feats.items():
        have = video_keys(f)
        for cam in cameras:
            if cam not in have:
                what = "is not a camera" if cam in f else "not found"
                raise PolicyConfigError(
                    f"policy.cameras: camera {cam!r} {what} in dataset {name}; its cameras: "
                    f"{', '.join(have) or 'none'}"
                )
            shapes.setdefault(cam, {})[name] = tuple(f[cam]["shape"])
    for cam, by in shapes.items():
        if len(set(by.values())) > 1:
            raise PolicyConfigError(f"camera {cam!r} differs in size between the datasets: {by}")


def chw(feature: Mapping[str, Any]) -> tuple[int, int, int]:
    """A camera feature's (C, H, W): LeRobot records (H, W, C) with ``names``; channels-first is read too."""
    shape = [int(x) for x in feature["shape"]]
    names = [str(n).lower() for n in (feature.get("names") or [])]
    if len(shape) != 3:
        raise PolicyConfigError(f"a camera feature needs a 3-D shape, got {shape}")
    if len(names) == 3 and names[0].startswith("channel"):
        return shape[0], shape[1], shape[2]
    h, w, c = shape
    return c, h, w


def dataset_features(specs: list[tuple[str, str, Path]]) -> dict[str, dict]:
    """dataset name -> its features, from LeRobot's metadata (``meta/info.json``)."""
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

    return {name: dict(LeRobotDatasetMetadata(repo_id, root=root).features) for name, repo_id, root in specs}


class ImageChunks:
    def __init__(
        self,
        specs: list[tuple[str, str, Path]],
        horizon: int,
        cameras: str | Sequence[str],
        state_key: str,
    ):
        """specs: (dataset name, repo_id, root) for each configured dataset; cameras: the camera keys read
        (one key or a list, resolved already, see :func:`cameras_for`)."""
        from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        self.horizon, self.state_key = horizon, state_key
        self.cameras = [cameras] if isinstance(cameras, str) else list(cameras)
        metas = {name: LeRobotDatasetMetadata(repo_id, root=root) for name, repo_id, root in specs}
        check_cameras(self.cameras, {n: m.features for n, m in metas.items()})
        for name, m in metas.items():
            missing = [k for k in (state_key, "action") if k not in m.features]
            if missing:
                raise PolicyConfigError(
                    f"dataset {name}: feature(s) {missing} not found (policy.state_key, the actions); "
                    f"it has: {', '.join(sorted(m.features))}"
                )
        self.datasets = {}
        for name, repo_id, root in specs:
            fps = metas[name].fps
            self.datasets[name] = LeRobotDataset(
                repo_id,
                root=root,
                delta_timestamps={"action": [i / fps for i in range(horizon)]},
                video_backend="pyav",
            )

    def sample(self, ref: ChunkRef) -> dict:
        ds = self.datasets[ref.dataset]
        ep = ds.meta.episodes[ref.dataset_episode_index]
        item = ds[int(ep["dataset_from_index"]) + ref.start]
        out = {cam: np.asarray(item[cam], dtype=np.float32) for cam in self.cameras}
        return out | {
            "observation.state": np.asarray(item[self.state_key], dtype=np.float32),
            "action": np.asarray(item["action"], dtype=np.float32),
            "action_is_pad": np.asarray(item["action_is_pad"], dtype=bool),
            "task": item["task"],
        }

    def stats(self) -> dict:
        from lerobot.datasets.compute_stats import aggregate_stats

        keys = (*self.cameras, self.state_key, "action")
        agg = aggregate_stats([{k: ds.meta.stats[k] for k in keys} for ds in self.datasets.values()])
        if self.state_key != "observation.state":
            agg["observation.state"] = agg.pop(self.state_key)
        return agg

    def dims(self) -> dict[str, tuple[int, ...]]:
        """Each camera's (C, H, W) and the state and action widths."""
        feats = next(iter(self.datasets.values())).meta.features
        out = {cam: chw(feats[cam]) for cam in self.cameras}
        return out | {
            "observation.state": tuple(feats[self.state_key]["shape"]),
            "action": tuple(feats["action"]["shape"]),
        }
