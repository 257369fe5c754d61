"""Stratified demo/rollout sampling of kept chunks (`eq:bc` as uniform sampling within each pool).

Draw i of the global stream is a pure function of (seed, i): the pool is chosen with probability
ratio[pool] / sum(ratio) and the index uniformly within that pool, independently, with replacement
(so the ratio holds in expectation, with binomial spread over a batch, not as an exact per-batch split).
Under ``world_size`` processes, rank r takes global draws r, r + W, r + 2W, ...: the ranks' shards are
disjoint and together are exactly the single-process stream. ``state_dict`` holds the position, so a
resumed run continues the same stream. Pure numpy; no torch.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ars.common.errors import ArsError

_BLOCK = 4096  # draws generated per RNG block; any draw is recomputed from (seed, its block)


class SamplerError(ArsError, ValueError):
    """Bad sampler settings; the message names the pool or key."""


class StratifiedSampler:
    """Infinite stream of ``(pool_name, index_in_pool)`` pairs for this rank.

    Args:
        pool_sizes: number of kept chunks per pool, e.g. {"demo": 577, "rollout": 1653}.
        ratio: relative sampling weight per pool, e.g. {"demo": 1, "rollout": 1} (the real-robot 1:1) or
            {"rollout": 1} (the simulation protocol: rollouts only). Pools missing from ``ratio`` are
            never drawn; a pool with a non-zero ratio must be non-empty.
        seed: stream seed.
        rank, world_size: this process's shard of the global stream.
    """

    def __init__(
        self,
        pool_sizes: dict[str, int],
        ratio: dict[str, float],
        seed: int,
        rank: int = 0,
        world_size: int = 1,
    ):
        if world_size < 1 or not (0 <= rank < world_size):
            raise SamplerError(f"need 0 <= rank < world_size, got rank={rank}, world_size={world_size}")
        unknown = sorted(set(ratio) - set(pool_sizes))
        if unknown:
            raise SamplerError(f"ratio names unknown pool(s) {unknown}; pools: {sorted(pool_sizes)}")
        for name, w in ratio.items():
            if not np.isfinite(w) or w < 0:
                raise SamplerError(f"ratio[{name!r}] must be a finite number >= 0, got {w}")
            if w > 0 and pool_sizes[name] <= 0:
                raise SamplerError(
                    f"pool {name!r} is empty but has sampling ratio {w}; give it chunks or set its ratio to 0"
                )
        self.pools = [p for p in sorted(ratio) if ratio[p] > 0]
        if not self.pools:
            raise SamplerError(f"every pool has ratio 0: {ratio}")
        w = np.array([float(ratio[p]) for p in self.pools])
        self.probs = w / w.sum()
        self.sizes = np.array([int(pool_sizes[p]) for p in self.pools], dtype=np.int64)
        self.seed, self.rank, self.world_size = int(seed), int(rank), int(world_size)
        self.position = 0  # draws this rank has yielded
        self._cache: tuple[int, np.ndarray, np.ndarray] | None = None

    def _block(self, b: int) -> tuple[np.ndarray, np.ndarray]:
        if self._cache is None or self._cache[0] != b:
            rng = np.random.default_rng([self.seed, b])
            pool = rng.choice(len(self.pools), size=_BLOCK, p=self.probs)
            # Uniform index within the chosen pool: floor(u * size) on one uniform per draw.
            index = np.minimum((rng.random(_BLOCK) * self.sizes[pool]).astype(np.int64), self.sizes[pool] - 1)
            self._cache = (b, pool, index)
        return self._cache[1], self._cache[2]

    def draw(self, i: int) -> tuple[str, int]:
        """Global draw ``i`` (shared by all ranks)."""
        pool, index = self._block(i // _BLOCK)
        k = i % _BLOCK
        return self.pools[int(pool[k])], int(index[k])

    def __iter__(self) -> Iterator[tuple[str, int]]:
        while True:
            i = self.position * self.world_size + self.rank
            self.position += 1
            yield self.draw(i)

    def take_arrays(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The next ``n`` draws of this rank as arrays (advances the position): ``pool`` (n,) indexes
        ``self.pools`` and ``index`` (n,) is the chunk within it. The same draws as ``n`` steps of the
        iterator, gathered from the RNG blocks at once (the training loop's per-step path)."""
        if n < 0:
            raise SamplerError(f"cannot take {n} draws")
        i = (self.position + np.arange(n, dtype=np.int64)) * self.world_size + self.rank
        self.position += n
        blocks, offset = np.divmod(i, _BLOCK)
        if n and blocks[0] == blocks[-1]:  # the usual case: the whole batch inside one RNG block
            bp, bi = self._block(int(blocks[0]))
            return bp[offset], bi[offset]
        pool = np.empty(n, dtype=np.int64)
        index = np.empty(n, dtype=np.int64)
        for b in np.unique(blocks):  # ascending, so the one-block cache is rebuilt at most once per block
            m = blocks == b
            bp, bi = self._block(int(b))
            pool[m], index[m] = bp[offset[m]], bi[offset[m]]
        return pool, index

    def take(self, n: int) -> list[tuple[str, int]]:
        """The next ``n`` draws of this rank (advances the position)."""
        it = iter(self)
        return [next(it) for _ in range(n)]

    def state_dict(self) -> dict:
        return {
            "seed": self.seed,
            "position": self.position,
            "rank": self.rank,
            "world_size": self.world_size,
            "pools": list(self.pools),
            "sizes": self.sizes.tolist(),
            "probs": self.probs.tolist(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Resume at a saved position; refuses a state saved for other pools, sizes, ratio or seed."""
        mine = self.state_dict()
        for key in ("seed", "pools", "sizes", "rank", "world_size"):
            if state.get(key) != mine[key]:
                raise SamplerError(
                    f"sampler state was saved with {key}={state.get(key)!r}, this sampler has {mine[key]!r}; "
                    "resume with the same selection, ratio, seed and number of processes"
                )
        if not np.allclose(state.get("probs", []), mine["probs"]):
            raise SamplerError(
                f"sampler state was saved with ratio {state.get('probs')}, this one is {mine['probs']}"
            )
        self.position = int(state["position"])
