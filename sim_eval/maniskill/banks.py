"""Banks of held-out initial states for ArsPickPlace evaluation: stored, hashed, replayed exactly.

A bank is a JSON file ``{"name", "scene", "states": [{"id", "seed"}], "hash"}``. A state is an env reset
seed: ``scene.make_env`` with ``reset(seed=s, options={"reconfigure": True})`` rebuilds the same scene,
objects, goal and robot joint noise bit for bit, so storing the seed stores the state. ``scene`` records
the settings the states were drawn under (env id, object catalogue, joint-noise std, control mode,
generator version); an evaluation under other settings is refused. The hash covers scene and states.
Bank seeds come from their own stream per bank and are checked disjoint from the data's seeds and from
the other banks.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ars.common import atomic
from ars.common.errors import ArsError

BANK_CODES = {"dev": 4, "test": 5}  # data generation uses 1 (demo), 2 (rollout); eval_seed uses 3


class BankError(ArsError, ValueError):
    """A missing, malformed or mismatched bank; the message names the file and the fix."""


# The version of the benchmark data's generator (sim_eval.datagen.benchmark_data) that a bank's states are
# drawn under: bump when the scene, the expert, the mix or the recording change what is produced. It lives
# here, beside the banks, so the evaluator checks a bank without importing the generator.
BENCHMARK_DATA_VERSION = 1


def scene_settings(generator_version: int = BENCHMARK_DATA_VERSION) -> dict:
    """The settings a bank's states depend on (those of ``scene.make_env`` defaults)."""
    return {
        "env_id": "ArsPickPlace-v1",
        "catalogue": "demo",
        "robot_init_qpos_noise": 0.02,
        "control_mode": "pd_ee_delta_pose",
        "generator_version": int(generator_version),
    }


@dataclass(frozen=True)
class Bank:
    name: str
    scene: dict
    ids: tuple[int, ...]
    seeds: tuple[int, ...]
    hash: str

    def __len__(self) -> int:
        return len(self.seeds)


def _digest(scene: dict, ids: Iterable[int], seeds: Iterable[int]) -> str:
    payload = json.dumps({"scene": scene, "ids": list(ids), "seeds": list(seeds)}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def bank_seeds(name: str, seed: int, n: int, exclude: set[int]) -> list[int]:
    """``n`` reset seeds of bank ``name`` (pure in (name, seed, n)), none of them in ``exclude``."""
    if name not in BANK_CODES:
        raise BankError(f"bank {name!r} is unknown; known banks: {', '.join(BANK_CODES)}")
    out: list[int] = []
    i = 0
    while len(out) < n:
        s = np.random.SeedSequence([int(seed), BANK_CODES[name], i]).generate_state(1)
        v = int(s[0] & 0x7FFFFFFF)
        if v not in exclude and v not in out:
            out.append(v)
        i += 1
    return out


def make_bank(name: str, seeds: list[int], scene: dict) -> Bank:
    ids = tuple(range(len(seeds)))
    return Bank(name, dict(scene), ids, tuple(int(s) for s in seeds), _digest(scene, ids, seeds))


def write_bank(bank: Bank, path: Path) -> Path:
    states = [{"id": i, "seed": s} for i, s in zip(bank.ids, bank.seeds, strict=True)]
    return atomic.write_json(
        Path(path), {"name": bank.name, "scene": bank.scene, "states": states, "hash": bank.hash}
    )


def load_bank(path: Path, scene: dict | None = None) -> Bank:
    """Read and check a bank file; with ``scene``, refuse a bank drawn under other scene settings."""
    path = Path(path)
    if not path.is_file():
        raise BankError(
            f"evaluation bank {path} not found; build it with "
            "`python -m sim_eval.datagen.benchmark_data out=DIR` (it writes DIR/banks/{dev,test}.json)"
        )
    try:
        raw = json.loads(path.read_text())
        ids = tuple(int(s["id"]) for s in raw["states"])
        seeds = tuple(int(s["seed"]) for s in raw["states"])
        bank = Bank(str(raw["name"]), dict(raw["scene"]), ids, seeds, str(raw["hash"]))
    except (ValueError, KeyError, TypeError) as e:
        raise BankError(f"evaluation bank {path} is malformed ({type(e).__name__}: {e})") from None
    if not seeds or len(set(ids)) != len(ids):
        raise BankError(f"evaluation bank {path}: needs at least one state and unique state ids")
    if _digest(bank.scene, ids, seeds) != bank.hash:
        raise BankError(f"evaluation bank {path}: its hash does not match its states (edited by hand?)")
    if scene is not None and bank.scene != scene:
        diff = {k: (bank.scene.get(k), scene.get(k)) for k in set(bank.scene) | set(scene)}
        diff = {k: v for k, v in diff.items() if v[0] != v[1]}
        raise BankError(
            f"evaluation bank {path} was drawn under other scene settings than this evaluation's "
            f"(bank, now): {diff}; regenerate the data and banks with the current settings"
        )
    return bank
