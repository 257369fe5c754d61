"""Chunk samples for state-input policies, assembled from in-memory columns (no video decoding).

For a kept chunk starting at t of an episode with frames 0..T:
``observation.state`` (d_s,) and ``observation.environment_state`` (d_e,) at t, the instruction, and
``action`` (H, d_a) = a_{t:t+H-1}, where steps past the episode's end repeat its last action and are
flagged in ``action_is_pad`` (H,) (LeRobot's convention). ``observation.environment_state`` is
composed from ``env_state_keys`` by ``policy.env_state`` (object and goal poses, or their positions
relative to the gripper: ManiSkill-style state observations).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from policy import env_state
from policy.chunk_pools import ChunkBatch, ChunkRef

STATE = "observation.state"
ENV_STATE = "observation.environment_state"
ACTION = "action"


@dataclass(frozen=True)
class Columns:
    """One dataset's columns. ``starts[e]`` is episode e's first row; arrays are (N, d) float32."""

    state: np.ndarray
    env_state: np.ndarray
    action: np.ndarray
    starts: np.ndarray
    lengths: np.ndarray
    tasks: list[str]


def load_columns(repo_id: str, root: Path, state_key: str, env_state_keys: list[str]) -> Columns:
    """Read the needed columns of a LeRobotDataset into memory (through LeRobot's reader)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    terms = env_state.parse(env_state_keys)
    sources = env_state.source_keys(terms)
    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    missing = [k for k in (state_key, ACTION, *sources) if k not in ds.meta.features]
    if missing:
        raise KeyError(f"dataset {root}: feature(s) {missing} not found; has {sorted(ds.meta.features)}")
    cols = ds.hf_dataset.with_format("numpy")
    table = ds.hf_dataset.with_format("arrow")

    def stack(key: str) -> np.ndarray:
        return column_array(table, cols, key)

    env = (
        env_state.compose({k: stack(k) for k in sources}, terms)
        if terms
        else np.zeros((len(cols), 0), dtype=np.float32)
    )
    eps = ds.meta.episodes
    tasks = [str((t or [""])[0]) for t in eps["tasks"]]
    return Columns(
        stack(state_key),
        env.astype(np.float32),
        stack(ACTION),
        np.asarray(eps["dataset_from_index"], dtype=np.int64),
        np.asarray(eps["length"], dtype=np.int64),
        tasks,
    )


def column_array(table: Any, cols: Any, key: str) -> np.ndarray:
    """Column ``key`` of a dataset as an (N, d) float32 array. Read through Arrow (one flat buffer: ~100x
    faster than the numpy format's per-row lists, which cost seconds a column on a benchmark dataset);
    the numpy format's path for a column Arrow cannot flatten (nulls, ragged lists). The same values."""
    import pyarrow as pa

    arr = table[key]
    if isinstance(arr, pa.ChunkedArray):
        arr = arr.combine_chunks()
    n = len(arr)
    if arr.null_count == 0:
        if pa.types.is_fixed_size_list(arr.type) and arr.flatten().null_count == 0:
            flat = arr.flatten().to_numpy(zero_copy_only=False)
            return np.asarray(flat, dtype=np.float32).reshape(n, arr.type.list_size)
        if pa.types.is_integer(arr.type) or pa.types.is_floating(arr.type) or pa.types.is_boolean(arr.type):
            return np.asarray(arr.to_numpy(zero_copy_only=False), dtype=np.float32).reshape(n, 1)
    return np.asarray(cols[key], dtype=np.float32).reshape(len(cols), -1)


def chunk_sample(c: Columns, episode: int, start: int, horizon: int) -> dict:
    """The training sample of one chunk (numpy arrays and the task string)."""
    n = int(c.lengths[episode])
    if not 0 <= start < n:
        raise IndexError(f"chunk start {start} outside episode {episode} with {n} frames")
    row0 = int(c.starts[episode])
    steps = np.arange(start, start + horizon)
    pad = steps > n - 1
    rows = row0 + np.minimum(steps, n - 1)
    return {
        STATE: c.state[row0 + start],
        ENV_STATE: c.env_state[row0 + start],
        ACTION: c.action[rows],
        "action_is_pad": pad,
        "task": c.tasks[episode],
    }


class StateChunks:
    """Samples of chunks across the configured datasets, keyed by dataset name."""

    def __init__(self, columns: dict[str, Columns], horizon: int):
        self.columns, self.horizon = columns, horizon

    def sample(self, ref: ChunkRef) -> dict:
        return chunk_sample(self.columns[ref.dataset], ref.dataset_episode_index, ref.start, self.horizon)

    def batch(self, chunks: ChunkBatch) -> dict:
        """The samples of ``chunks`` stacked, as ``collate([self.sample(r) for r in chunks.refs()])`` would
        stack them (numpy arrays with a leading batch axis, and the list of tasks), built with one fancy
        index per dataset instead of one sample at a time."""
        n, h = len(chunks.start), self.horizon
        codes = chunks.dataset_code
        single = n > 0 and codes.min() == codes.max()  # the usual case: every draw from one dataset
        tasks: list[str] = [""] * n
        out: dict = {"task": tasks}  # the key order collate gives
        for code in [int(codes[0])] if single else np.unique(codes).tolist():
            c = self.columns[chunks.names[code]]
            m = slice(None) if single else np.flatnonzero(codes == code)
            ep, start = chunks.dataset_episode_index[m], chunks.start[m]
            length = c.lengths[ep]
            bad = (start < 0) | (start >= length)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                raise IndexError(
                    f"chunk start {int(start[k])} outside episode {int(ep[k])} with {int(length[k])} frames"
                )
            row0 = c.starts[ep]
            steps = start[:, None] + np.arange(h)
            last = (length - 1)[:, None]
            parts = {
                STATE: c.state[row0 + start],
                ENV_STATE: c.env_state[row0 + start],
                ACTION: c.action[row0[:, None] + np.minimum(steps, last)],
                "action_is_pad": steps > last,
            }
            if single:
                out.update(parts)
                tasks[:] = [c.tasks[e] for e in ep.tolist()]
                break
            for key, value in parts.items():
                if key not in out:
                    out[key] = np.empty((n, *value.shape[1:]), dtype=value.dtype)
                out[key][m] = value
            for k, e in zip(m.tolist(), ep.tolist(), strict=True):
                tasks[k] = c.tasks[e]
        return out

    def stats(self) -> dict[str, dict[str, np.ndarray]]:
        """Normalisation statistics (mean, std, min, max) over every frame of every dataset."""
        out = {}
        for key, attr in ((STATE, "state"), (ENV_STATE, "env_state"), (ACTION, "action")):
            x = np.concatenate([getattr(c, attr) for c in self.columns.values()], axis=0).astype(np.float64)
            out[key] = {
                "mean": x.mean(0).astype(np.float32),
                "std": np.maximum(x.std(0), 1e-6).astype(np.float32),
                "min": x.min(0).astype(np.float32),
                "max": x.max(0).astype(np.float32),
            }
        return out
