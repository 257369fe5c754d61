"""Build the embedded ManiSkill demo data: clean demos and fault-injected rollouts as LeRobot datasets.

    python -m sim_eval.datagen.demo_data out=DIR demos=20 rollouts=40 seed=0 [image_size=128]

Layout under ``out``: ``maniskill_demos/`` and ``maniskill_rollouts/`` (LeRobotDataset v3, each with
``ars_episodes.parquet``), ``.episodes/<source>_<i>.npz`` (the resumable per-episode cache) and
``manifest.json`` (written last; when it matches the request nothing is redone).
"""

from __future__ import annotations

import json
import logging
import shutil
import sys
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

from ars.common.atomic import write_json
from ars.common.progress import progress_bar
from sim_eval.datagen.cli_args import ArgError, GenerateArgs, parse_args
from sim_eval.maniskill.episode_record import EpisodeRecord, load_record, save_record
from sim_eval.maniskill.features import FPS

GENERATOR_VERSION = 1  # bump when scene, expert, faults or recording change what is produced
DATASETS = {
    "demo": ("maniskill_demos", "ars_learn/maniskill_demos"),
    "rollout": ("maniskill_rollouts", "ars_learn/maniskill_rollouts"),
}
CACHE_DIR = ".episodes"
MANIFEST = "manifest.json"


def _params(args: GenerateArgs) -> dict:
    return {
        "generator_version": GENERATOR_VERSION,
        "n_demos": args.demos,
        "n_rollouts": args.rollouts,
        "seed": args.seed,
        "image_size": args.image_size,
    }


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def dataset_paths(out_dir: Path) -> dict[str, Path]:
    return {source: Path(out_dir) / folder for source, (folder, _) in DATASETS.items()}


def cache_path(out_dir: Path, source: str, index: int) -> Path:
    return Path(out_dir) / CACHE_DIR / f"{source}_{index}.npz"


def _prepare_cache(out_dir: Path, args: GenerateArgs) -> None:
    """Cached episodes depend on (seed, image size, generator version); drop a stale cache."""
    cache = Path(out_dir) / CACHE_DIR
    key = {k: v for k, v in _params(args).items() if k not in ("n_demos", "n_rollouts")}
    if _read_json(cache / "cache_key.json") not in (None, key):
        shutil.rmtree(cache)
    cache.mkdir(parents=True, exist_ok=True)
    write_json(cache / "cache_key.json", key)


def _episode_list(args: GenerateArgs) -> list[tuple[str, int]]:
    return [("demo", i) for i in range(args.demos)] + [("rollout", i) for i in range(args.rollouts)]


def simulate_missing(out_dir: Path, args: GenerateArgs) -> dict[str, float]:
    """Simulate every episode that has no cache file yet; returns seconds by activity."""
    missing = [(s, i) for s, i in _episode_list(args) if not cache_path(out_dir, s, i).exists()]
    timings = Counter({"render": 0.0, "simulate": 0.0, "episodes": 0})
    if not missing:
        return dict(timings)
    from sim_eval.maniskill.rollout import episode_seed, simulate_episode
    from sim_eval.maniskill.scene import make_env

    env = make_env(args.image_size)
    try:
        bar = progress_bar(
            missing,
            desc="simulating episodes",
            unit="ep",
            disable=not args.progress,
        )
        for source, index in bar:
            record, spent = simulate_episode(env, source, episode_seed(args.seed, source, index))
            save_record(record, cache_path(out_dir, source, index))
            timings.update(spent)
            timings["episodes"] += 1
            bar.set_postfix_str(f"{source} {index}: {record.meta.outcome}")
    finally:
        env.close()
    return dict(timings)


def _records(out_dir: Path, source: str, n: int) -> Iterator[EpisodeRecord]:
    for i in range(n):
        yield load_record(cache_path(out_dir, source, i))


def _summary(out_dir: Path, args: GenerateArgs) -> dict:
    from sim_eval.datagen.lerobot_writer import read_sidecar

    summary: dict = {}
    for source, path in dataset_paths(out_dir).items():
        table = read_sidecar(path)
        faults = Counter(f for row in table["faults"] for f in row.split(",") if f)
        summary[source] = {
            "episodes": int(len(table)),
            "outcomes": {k: int(v) for k, v in table["outcome"].value_counts().items()},
            "faults": dict(sorted(faults.items())),
        }
    return summary


def build_demo_data(
    out_dir: Path,
    n_demos: int = 20,
    n_rollouts: int = 40,
    seed: int = 0,
    image_size: int = 128,
    progress: bool = True,
) -> dict[str, Path]:
    """Build (or reuse) the demo and rollout datasets under ``out_dir``; returns their roots.

    Resumable: finished episodes are cached one file each and not simulated again; the datasets
    are rewritten from the cache; ``manifest.json`` is written last, and when it already matches
    the request this returns without touching the simulator.
    """
    args = GenerateArgs(Path(out_dir), n_demos, n_rollouts, seed, image_size, progress)
    out_dir = Path(out_dir)
    paths = dataset_paths(out_dir)
    manifest = _read_json(out_dir / MANIFEST)
    if (
        manifest is not None
        and manifest.get("params") == _params(args)
        and all(p.is_dir() for p in paths.values())
    ):
        return paths
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / MANIFEST).unlink(missing_ok=True)
    t0 = time.perf_counter()
    _prepare_cache(out_dir, args)
    timings = simulate_missing(out_dir, args)
    t1 = time.perf_counter()
    from sim_eval.datagen.lerobot_writer import write_dataset

    counts = {"demo": args.demos, "rollout": args.rollouts}
    for source, (_folder, repo_id) in DATASETS.items():
        write_dataset(
            _records(out_dir, source, counts[source]),
            paths[source],
            repo_id,
            FPS,
            image_size,
            total=counts[source],
            progress=args.progress,
        )
    t2 = time.perf_counter()
    write_json(
        out_dir / MANIFEST,
        {
            "params": _params(args),
            "fps": FPS,
            "datasets": {s: {"path": DATASETS[s][0], "repo_id": DATASETS[s][1]} for s in DATASETS},
            "summary": _summary(out_dir, args),
            "seconds": {
                "simulate_and_render": round(t1 - t0, 2),
                "write": round(t2 - t1, 2),
                "episodes_simulated": int(timings.get("episodes", 0)),
            },
        },
    )
    return paths


def main(argv: list[str] | None = None) -> int:
    # Without system FFmpeg LeRobot logs a long torchcodec traceback on import; pyav is used instead.
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
    try:
        args = parse_args(sys.argv[1:] if argv is None else argv)
    except ArgError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    paths = build_demo_data(args.out, args.demos, args.rollouts, args.seed, args.image_size, args.progress)
    manifest = _read_json(Path(args.out) / MANIFEST) or {}
    for source, path in paths.items():
        print(f"{source}: {path}  {json.dumps(manifest.get('summary', {}).get(source, {}))}")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
