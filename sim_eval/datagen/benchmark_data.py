"""Data of the curation benchmark, generated before any stage runs: behaviour rollouts, the expert
reference pool and the two evaluation banks.

    python -m sim_eval.datagen.benchmark_data out=data/benchmark [rollouts=300 experts=300 dev=30 test=50
        seed=0 render=false image_size=64]

Episodes are simulated without rendering (state-only policies and the privileged scorer need no pixels);
``render=true`` is the separate, optional step that replays each cached episode with the camera on (the
episode is bit-identical: it is re-simulated from its seed and plan and checked against the cache) and
rewrites the datasets with a video feature, for a visual scorer or a report video. Whether frames were
rendered is part of the manifest's fingerprint and of the datasets' info (so of every score-cache key).

Layout under ``out``: ``rollouts/`` and ``experts/`` (LeRobotDataset v3 with ``ars_episodes.parquet``;
``rollouts/benchmark_episodes.parquet`` has per episode the scenario, outcome, length and fault
intervals), ``banks/dev.json`` and ``banks/test.json``, ``.episodes/`` (the resumable per-episode cache)
and ``manifest.json`` (written last; when it matches the request nothing is redone).
"""

from __future__ import annotations

import hashlib
import json
import logging
import shutil
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ars.common import atomic
from ars.common.cli_args import Arg, ArgError, parse
from ars.common.progress import progress_bar
from sim_eval.datagen.cli_args import check_generator_args
from sim_eval.maniskill import banks
from sim_eval.maniskill.fault_mix import (
    DEFAULT_WEIGHTS,
    WAIT_UNTIL,
    bad_chunk_mask,
    fault_intervals,
    sample_scenario,
    scenario_segments,
)

GENERATOR_VERSION = banks.BENCHMARK_DATA_VERSION  # bump it there (the evaluator reads it from banks)
MANIFEST = "manifest.json"
EPISODES_TABLE = "benchmark_episodes.parquet"
KINDS = {
    "rollout": ("rollouts", "ars_learn/benchmark_rollouts"),
    "expert": ("experts", "ars_learn/benchmark_experts"),
}
_SOURCE = {"rollout": "rollout", "expert": "demo"}
_MIX_STREAM = 0xB3
HORIZON = 10  # the chunk horizon the manifest's bad-chunk share is counted at
MAX_WORKERS = 64


@dataclass(frozen=True)
class BenchmarkArgs:
    out: Path
    rollouts: int = 300
    experts: int = 300
    dev: int = 30
    test: int = 50
    seed: int = 0
    render: bool = False
    image_size: int = 64
    progress: bool = True
    workers: int = 2  # processes that simulate (or render) episodes; not part of the data's identity

    def __post_init__(self) -> None:
        counts = {
            "rollouts": (self.rollouts, "behaviour rollout"),
            "experts": (self.experts, "expert episode"),
            "dev": (self.dev, "dev-bank state"),
            "test": (self.test, "test-bank state"),
        }
        check_generator_args(counts, self.seed, self.image_size, min_size=32, max_size=512)
        if not isinstance(self.workers, int) or not 1 <= self.workers <= MAX_WORKERS:
            raise ArgError(
                f"workers={self.workers!r}: the number of simulation processes must be an integer in "
                f"1..{MAX_WORKERS} (one per core is fastest; 1 runs in this process)"
            )


SPEC = {
    "out": Arg(str, help="output folder, e.g. out=data/benchmark"),
    "rollouts": Arg(int, 300, "behaviour rollouts (the mixed-quality data curation judges)"),
    "experts": Arg(int, 300, "clean expert episodes (the expert-only reference row)"),
    "dev": Arg(int, 30, "states in the dev bank (design iterations)"),
    "test": Arg(int, 50, "states in the test bank (the frozen configuration's evaluation)"),
    "seed": Arg(int, 0, "base seed"),
    "render": Arg(bool, False, "also render the camera (a separate pass over the cached episodes)"),
    "image_size": Arg(int, 64, "camera resolution when rendering (square, pixels)"),
    "progress": Arg(bool, True, "show progress bars"),
    "workers": Arg(
        int, 2, f"simulation processes, 1..{MAX_WORKERS} (episodes are identical whatever the count)"
    ),
}


def params(a: BenchmarkArgs) -> dict:
    mix = {"weights": DEFAULT_WEIGHTS, "wait_until": list(WAIT_UNTIL)}
    return {
        "generator_version": GENERATOR_VERSION,
        "rollouts": a.rollouts,
        "experts": a.experts,
        "dev": a.dev,
        "test": a.test,
        "seed": a.seed,
        "mix": mix,
        "rendered": a.render,
        "image_size": a.image_size if a.render else None,
    }


def fingerprint(p: dict) -> str:
    return hashlib.sha256(json.dumps(p, sort_keys=True).encode()).hexdigest()[:16]


def episode_seed(seed: int, kind: str, index: int) -> int:
    from sim_eval.maniskill.rollout import episode_seed as seed_of

    return seed_of(seed, _SOURCE[kind], index)


def plan_for(kind: str, ep_seed: int):
    """(make_plan, faults label) of an episode: the expert for ``expert``, a drawn scenario otherwise."""
    from sim_eval.maniskill.plan import expert_plan

    if kind == "expert":
        return (lambda cfg: expert_plan()), ""
    plan = sample_scenario(np.random.default_rng([ep_seed, _MIX_STREAM]), DEFAULT_WEIGHTS, WAIT_UNTIL)
    return (lambda cfg: scenario_segments(cfg, plan)), plan.label


def _cache(out: Path, rendered: bool) -> Path:
    return Path(out) / (".episodes_rendered" if rendered else ".episodes")


def cache_path(out: Path, kind: str, i: int, rendered: bool = False) -> Path:
    return _cache(out, rendered) / f"{kind}_{i}.npz"


def _prepare_cache(out: Path, key: dict, rendered: bool) -> None:
    folder = _cache(out, rendered)
    path = folder / "cache_key.json"
    old = json.loads(path.read_text()) if path.is_file() else None
    if old not in (None, key):
        shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic.write_json(path, key)


def counts(a: BenchmarkArgs) -> dict[str, int]:
    """Episodes per kind (``rollout``, ``expert``)."""
    return {"rollout": a.rollouts, "expert": a.experts}


def missing(out: Path, a: BenchmarkArgs, rendered: bool, kinds: tuple[str, ...] = tuple(KINDS)) -> list:
    """(kind, index) of the episodes of ``kinds`` with no cache file yet (unrendered or ``rendered``)."""
    return [
        (kind, i)
        for kind in kinds
        for i in range(counts(a)[kind])
        if not cache_path(out, kind, i, rendered).exists()
    ]


def run_episodes(out: Path, a: BenchmarkArgs, rendered: bool, todo: list, progress: bool = False) -> None:
    """Simulate (or, ``rendered``, replay with the camera, checked against the unrendered cache) the
    episodes ``todo`` in one scene, one cache file each (atomic: a worker killed mid-way loses one)."""
    from sim_eval.maniskill.episode_record import load_record, save_record
    from sim_eval.maniskill.heap import freeze_set_up_heap
    from sim_eval.maniskill.rollout import simulate_plan
    from sim_eval.maniskill.scene import make_env

    env = make_env(a.image_size)
    freeze_set_up_heap()
    desc = "rendering episodes" if rendered else "simulating episodes"
    bar = progress_bar(todo, desc=desc, unit="ep", disable=not progress)
    try:
        for kind, i in bar:
            s = episode_seed(a.seed, kind, i)
            make_plan, label = plan_for(kind, s)
            record, _ = simulate_plan(env, _SOURCE[kind], s, make_plan, label, render=rendered)
            if rendered:
                _check_replay(record, load_record(cache_path(out, kind, i)), kind, i)
            save_record(record, cache_path(out, kind, i, rendered))
    finally:
        env.close()


def run_in_processes(out: Path, a: BenchmarkArgs, rendered: bool, todo: list) -> None:
    """:func:`run_episodes` over ``todo`` in ``a.workers`` processes, each with its own scene and every
    ``workers``-th episode (an episode is bit-identical whichever process or order runs it: the scene is
    rebuilt for each). Progress: the parent counts the cache files every two seconds."""
    workers = max(1, min(a.workers, len(todo)))
    if workers == 1:
        run_episodes(out, a, rendered, todo, progress=a.progress)
        return
    import multiprocessing as mp
    from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait

    kinds = tuple(sorted({k for k, _ in todo}))
    verb = "rendering" if rendered else "simulating"
    bar = progress_bar(
        total=len(todo), desc=f"{verb} episodes ({workers} processes)", unit="ep", disable=not a.progress
    )
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(run_episodes, out, a, rendered, todo[w::workers]) for w in range(workers)]
        while True:
            done, pending = wait(futures, timeout=2.0, return_when=FIRST_EXCEPTION)
            left = len(missing(out, a, rendered, kinds))
            bar.update(max(len(todo) - left - bar.n, 0))
            if not pending or any(f.exception() for f in done):
                break
        for f in futures:
            f.result()  # re-raises a worker's error (e.g. a replay that diverged), naming the episode
    bar.close()


def _simulate(out: Path, a: BenchmarkArgs, rendered: bool, kinds: tuple[str, ...] = tuple(KINDS)) -> dict:
    """Simulate (or, ``rendered``, replay with the camera) every episode of ``kinds`` not cached yet."""
    todo = missing(out, a, rendered, kinds)
    spent = {"seconds": 0.0, "episodes": len(todo)}
    if not todo:
        return spent
    t0 = time.perf_counter()
    run_in_processes(out, a, rendered, todo)
    spent["seconds"] = round(time.perf_counter() - t0, 2)
    return spent


def prepare_rendered_cache(out: Path, a: BenchmarkArgs) -> None:
    """The rendered episode cache for ``a.image_size`` (dropped when the seed, mix or image size changed)."""
    key = {"generator_version": GENERATOR_VERSION, "seed": a.seed, "mix": params(a)["mix"]}
    _prepare_cache(out, {**key, "image_size": a.image_size}, rendered=True)


def replay_rendered(out: Path, a: BenchmarkArgs, kinds: tuple[str, ...] = tuple(KINDS)) -> dict:
    """Replay the cached episodes of ``kinds`` with the camera on at ``a.image_size`` (resumable: one file
    per episode under ``.episodes_rendered``); returns ``{"seconds", "episodes"}`` of this call. The
    unrendered cache must hold every episode."""
    prepare_rendered_cache(out, a)
    return _simulate(out, a, rendered=True, kinds=kinds)


def _check_replay(rendered, cached, kind: str, i: int) -> None:
    from sim_eval.maniskill.features import NUMERIC_KEYS

    for key in NUMERIC_KEYS:
        if not np.array_equal(rendered.arrays[key], cached.arrays[key]):
            raise RuntimeError(
                f"{kind} episode {i}: the rendering replay diverged from the cached simulation in {key}; "
                "delete the cache folder and generate again"
            )


def episode_row(index: int, record) -> dict:
    """One row of ``benchmark_episodes.parquet``: scenario, outcome, length, fault intervals (inclusive
    frames, JSON) and the candidate and bad chunk counts at ``HORIZON``."""
    iv = fault_intervals(record.arrays["segment"])
    starts = np.arange(max(record.num_frames - HORIZON, 0))
    return {
        "episode_index": index,
        "scenario": record.meta.faults or "clean",
        "outcome": record.meta.outcome,
        "length": record.num_frames,
        "fault_intervals": json.dumps(iv),
        "candidate_chunks": int(starts.size),
        "bad_chunks": int(bad_chunk_mask(starts, HORIZON, iv).sum()),
    }


def _summary(table) -> dict:
    by = Counter(zip(table["scenario"], table["outcome"], strict=True))
    lengths = table.groupby("outcome")["length"].agg(["mean", "std", "min", "max"]).round(1)
    return {
        "rollout_outcomes": {k: int(v) for k, v in table["outcome"].value_counts().items()},
        "by_scenario": {f"{s}/{o}": int(v) for (s, o), v in sorted(by.items())},
        "length_by_outcome": {o: {k: float(x) for k, x in row.items()} for o, row in lengths.iterrows()},
        "bad_chunk_share": float(table["bad_chunks"].sum() / max(table["candidate_chunks"].sum(), 1)),
        "bad_chunk_horizon": HORIZON,
    }


def write_kind(out: Path, a: BenchmarkArgs, kind: str, progress: bool) -> list[dict]:
    """Write the LeRobot dataset of ``kind`` from the episode cache; returns the rollouts' table rows
    (:func:`episode_row`; none for the experts)."""
    from sim_eval.datagen.lerobot_writer import write_dataset
    from sim_eval.maniskill.episode_record import load_record
    from sim_eval.maniskill.features import FPS

    rows: list[dict] = []
    n = counts(a)[kind]

    def records():
        """The cached records in order; the rollouts' table rows are taken on the way (one read each)."""
        for i in range(n):
            record = load_record(cache_path(out, kind, i, a.render))
            if kind == "rollout":
                rows.append(episode_row(i, record))
            yield record

    folder, repo_id = KINDS[kind]
    size = a.image_size if a.render else None
    write_dataset(records(), out / folder, repo_id, FPS, size, total=n, progress=progress)
    return rows


def build(a: BenchmarkArgs) -> dict:
    """Generate (or reuse) everything; returns the manifest."""
    out = Path(a.out)
    p = params(a)
    manifest_path = out / MANIFEST
    if manifest_path.is_file():
        old = json.loads(manifest_path.read_text())
        if old.get("params") == p:
            return old
    out.mkdir(parents=True, exist_ok=True)
    manifest_path.unlink(missing_ok=True)
    key = {"generator_version": GENERATOR_VERSION, "seed": a.seed, "mix": p["mix"]}
    _prepare_cache(out, key, rendered=False)
    sim = _simulate(out, a, rendered=False)
    render = {"seconds": 0.0, "episodes": 0}
    if a.render:
        render = replay_rendered(out, a)
    t0 = time.perf_counter()
    import pandas as pd

    if a.workers >= 2 and a.experts > 0:  # the two datasets at once: LeRobot's writer is one process each
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as pool:
            experts = pool.submit(write_kind, out, a, "expert", False)
            rows = write_kind(out, a, "rollout", a.progress)
            experts.result()
    else:
        rows = write_kind(out, a, "rollout", a.progress)
        write_kind(out, a, "expert", a.progress)
    table = pd.DataFrame(rows)
    atomic.write_parquet(out / KINDS["rollout"][0] / EPISODES_TABLE, table)
    write_seconds = round(time.perf_counter() - t0, 2)
    data_seeds = {
        episode_seed(a.seed, k, i)
        for k, n in (("rollout", a.rollouts), ("expert", a.experts))
        for i in range(n)
    }
    scene = banks.scene_settings(GENERATOR_VERSION)
    dev = banks.make_bank("dev", banks.bank_seeds("dev", a.seed, a.dev, data_seeds), scene)
    test = banks.make_bank(
        "test", banks.bank_seeds("test", a.seed, a.test, data_seeds | set(dev.seeds)), scene
    )
    for bank in (dev, test):
        banks.write_bank(bank, out / "banks" / f"{bank.name}.json")
    n_eps = a.rollouts + a.experts
    manifest = {
        "params": p,
        "fingerprint": fingerprint(p),
        "datasets": {k: {"path": v[0], "repo_id": v[1]} for k, v in KINDS.items()},
        "banks": {
            b.name: {"path": f"banks/{b.name}.json", "states": len(b), "hash": b.hash} for b in (dev, test)
        },
        "summary": _summary(table),
        "seconds": {
            "simulate": sim["seconds"],
            "episodes_simulated": sim["episodes"],
            "simulate_episodes_per_s": round(sim["episodes"] / sim["seconds"], 2) if sim["seconds"] else None,
            "render": render["seconds"],
            "episodes_rendered": render["episodes"],
            "render_episodes_per_s": round(render["episodes"] / render["seconds"], 2)
            if render["seconds"]
            else None,
            "write": write_seconds,
            "episodes": n_eps,
        },
    }
    atomic.write_json(manifest_path, manifest)
    return manifest


def main(argv: list[str] | None = None) -> int:
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
    try:
        values = parse(sys.argv[1:] if argv is None else argv, SPEC)
        if not values.get("out"):
            raise ArgError("out= needs a folder, e.g. out=data/benchmark")
        values["out"] = Path(values["out"])
        args = BenchmarkArgs(**values)
    except ArgError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    m = build(args)
    s = m["summary"]
    print(f"benchmark data {m['fingerprint']} at {args.out}: rollout outcomes {s['rollout_outcomes']}")
    print(
        f"  bad-chunk share (H={s['bad_chunk_horizon']}): {s['bad_chunk_share']:.3f}; "
        f"lengths {s['length_by_outcome']}"
    )
    print(f"  banks: {m['banks']}\n  seconds: {m['seconds']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
