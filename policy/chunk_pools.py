"""Kept chunks grouped into sampling pools (demo, rollout), from a curation selection table.

A chunk is identified by its start t (original frame index) in an episode; the training data for it is
o_t, the instruction and a_{t:t+H-1}. Pools are ordered by (episode_index, frame_index) so that an
index drawn by :class:`policy.sampler.StratifiedSampler` always names the same chunk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ars.common.errors import ArsError

POOLS = ("demo", "rollout")
_NEEDED = ("episode_index", "frame_index", "kept", "source")


class PoolError(ArsError, ValueError):
    pass


@dataclass(frozen=True)
class ChunkRef:
    """One kept chunk: global episode index, the dataset and its own episode index, and the start t."""

    episode_index: int
    dataset: str
    dataset_episode_index: int
    start: int


@dataclass(frozen=True)
class ChunkPools:
    tables: dict[str, pd.DataFrame]

    def __post_init__(self) -> None:
        # Column arrays per pool: a draw is an array lookup, not a pandas row (.iloc costs ~50 us, and the
        # training loop makes batch_size of them per step).
        cols = {
            pool: (
                t["episode_index"].to_numpy(dtype="int64"),
                t["dataset"].astype(str).to_numpy(),
                t["dataset_episode_index"].to_numpy(dtype="int64"),
                t["frame_index"].to_numpy(dtype="int64"),
            )
            for pool, t in self.tables.items()
        }
        object.__setattr__(self, "_columns", cols)
        # Dataset names as integer codes (a batch groups its draws by dataset without comparing strings)
        names = sorted({str(d) for _, ds, _, _ in cols.values() for d in ds})
        code = {n: i for i, n in enumerate(names)}
        codes = {
            pool: np.fromiter((code[str(d)] for d in c[1]), np.int64, len(c[1])) for pool, c in cols.items()
        }
        object.__setattr__(self, "_names", tuple(names))
        object.__setattr__(self, "_codes", codes)

    @classmethod
    def from_selection(cls, selection: pd.DataFrame) -> ChunkPools:
        """Build pools from ``curate/selection.parquet`` (only ``kept`` rows enter a pool)."""
        missing = [c for c in _NEEDED if c not in selection.columns]
        if missing:
            raise PoolError(f"selection table lacks column(s) {missing}; it needs {list(_NEEDED)}")
        bad = sorted(set(selection["source"]) - set(POOLS))
        if bad:
            raise PoolError(f"selection has unknown source(s) {bad}; expected {POOLS}")
        kept = selection[selection["kept"].astype(bool)].copy()
        if "dataset" not in kept.columns:
            kept["dataset"] = ""
            kept["dataset_episode_index"] = kept["episode_index"]
        kept = kept.sort_values(["episode_index", "frame_index"], kind="stable")
        return cls({p: kept[kept["source"] == p].reset_index(drop=True) for p in POOLS})

    def sizes(self) -> dict[str, int]:
        return {p: len(t) for p, t in self.tables.items()}

    def chunk(self, pool: str, index: int) -> ChunkRef:
        ep, ds, local, start = self._columns[pool]
        if not 0 <= index < len(ep):
            raise IndexError(f"chunk {index} outside pool {pool!r} of {len(ep)} chunks")
        return ChunkRef(int(ep[index]), str(ds[index]), int(local[index]), int(start[index]))

    def gather(self, pools: list[str], pool: np.ndarray, index: np.ndarray) -> ChunkBatch:
        """The chunks of a batch of draws at once: draw k is chunk ``index[k]`` of pool ``pools[pool[k]]``
        (the arrays :meth:`policy.sampler.StratifiedSampler.take_arrays` returns), in draw order."""
        n = len(pool)
        out = [np.empty(n, dtype=np.int64) for _ in range(4)]  # episode, dataset code, local, start
        for k, name in enumerate(pools):
            m = pool == k
            if not m.any():
                continue
            ep, _, loc, st = self._columns[name]
            idx = index[m] if len(pools) > 1 else index
            if idx.min() < 0 or idx.max() >= len(ep):
                raise IndexError(f"chunk {int(idx.max())} outside pool {name!r} of {len(ep)} chunks")
            for target, column in zip(out, (ep, self._codes[name], loc, st), strict=True):
                if len(pools) > 1:
                    target[m] = column[idx]
                else:
                    target[:] = column[idx]
        return ChunkBatch(out[0], out[1], out[2], out[3], self._names)


@dataclass(frozen=True)
class ChunkBatch:
    """A batch of kept chunks as arrays (n,): the fields of :class:`ChunkRef`, one entry per draw (the
    dataset as a code into ``names``)."""

    episode_index: np.ndarray
    dataset_code: np.ndarray  # index into ``names``
    dataset_episode_index: np.ndarray
    start: np.ndarray
    names: tuple[str, ...]

    @property
    def dataset(self) -> list[str]:
        return [self.names[c] for c in self.dataset_code.tolist()]

    def refs(self) -> list[ChunkRef]:
        return [
            ChunkRef(int(e), d, int(i), int(s))
            for e, d, i, s in zip(
                self.episode_index, self.dataset, self.dataset_episode_index, self.start, strict=True
            )
        ]
