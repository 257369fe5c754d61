"""Camera frames on demand for data simulated without rendering (the curation benchmark's and the demo's).

A visual scorer (ARS, GVL, TOPReward) needs video; the embedded default is simulated state-only because
the state policy and the privileged scorer need no pixels. :func:`ensure_rendered` is the one place that
renders on demand: it replays the cached episodes of the datasets a scorer will read (``rollout`` and/or
``expert``, the first ``limit`` of each) with the camera on, checks every replayed state against the
cache (bit for bit), and writes them as LeRobot datasets with a video feature under
``<out>/rendered/<size>px/<folder>``. Each written folder has a manifest beside it (``<folder>.json``:
the source data's fingerprint, image size, episodes), written last: when it matches, nothing is redone,
and an interrupted render resumes from the per-episode cache. A file lock keeps two jobs of one grid
from writing the same folder at once.
"""

from __future__ import annotations

import fcntl
import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ars.common import atomic
from ars.common.errors import MissingInput
from sim_eval.datagen import benchmark_data as bd

RENDER_VERSION = 1  # bump when what a rendered folder holds changes


def rendered_dir(out: Path, image_size: int) -> Path:
    """Where the rendered copies of the data at ``out`` go for ``image_size`` pixels."""
    return Path(out) / "rendered" / f"{image_size}px"


def _source_manifest(out: Path) -> dict:
    path = Path(out) / bd.MANIFEST
    if not path.is_file():
        raise MissingInput(f"no benchmark data at {out} (no {bd.MANIFEST}): generate it first")
    return json.loads(path.read_text())


def _args(manifest: dict, out: Path, image_size: int, progress: bool) -> bd.BenchmarkArgs:
    p = manifest["params"]
    return bd.BenchmarkArgs(
        out=Path(out),
        rollouts=p["rollouts"],
        experts=p["experts"],
        dev=p["dev"],
        test=p["test"],
        seed=p["seed"],
        render=True,
        image_size=image_size,
        progress=progress,
    )


def _key(manifest: dict, kind: str, n: int, image_size: int) -> dict:
    return {
        "render_version": RENDER_VERSION,
        "source_fingerprint": manifest["fingerprint"],
        "kind": kind,
        "episodes": n,
        "image_size": image_size,
    }


@contextmanager
def _locked(folder: Path) -> Iterator[None]:
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def ensure_rendered(
    out: Path,
    kinds: dict[str, int | None],
    image_size: int,
    progress: bool = True,
    log=None,
    workers: int = 2,
) -> dict[str, Path]:
    """Rendered dataset roots for ``kinds`` (kind -> episodes to render, None = all) of the benchmark data
    at ``out``; renders what is missing, in ``workers`` processes. Data generated with ``render=true`` at
    this size is returned as
    it is. Raises FileNotFoundError when the data is not generated."""
    manifest = _source_manifest(out)
    p = manifest["params"]
    if p["rendered"] and p["image_size"] == image_size:
        return {kind: Path(out) / bd.KINDS[kind][0] for kind in kinds}
    folder = rendered_dir(out, image_size)
    roots: dict[str, Path] = {}
    with _locked(folder):
        a = _args(manifest, out, image_size, progress)
        total = bd.counts(a)
        for kind, limit in kinds.items():
            name, repo_id = bd.KINDS[kind]
            n = total[kind] if limit is None else min(int(limit), total[kind])
            root, mpath = folder / name, folder / f"{name}.json"
            key = _key(manifest, kind, n, image_size)
            old = json.loads(mpath.read_text()) if mpath.is_file() else None
            if old is not None and old.get("key") == key:
                roots[kind] = root
                continue
            mpath.unlink(missing_ok=True)
            if log is not None:
                log(f"rendering the camera for {n} {kind} episodes at {image_size} px -> {root}")
            t0 = time.perf_counter()
            spent = _replay(out, _limited(a, kind, n), kind, workers)
            _write(out, root, repo_id, kind, n, image_size, progress)
            atomic.write_json(
                mpath,
                {
                    "key": key,
                    "fingerprint": bd.fingerprint(key),
                    "seconds": round(time.perf_counter() - t0, 2),
                    "episodes_rendered": spent["episodes"],
                },
            )
            roots[kind] = root
    return roots


def _replay(out: Path, a: bd.BenchmarkArgs, kind: str, workers: int) -> dict:
    """Replay the missing episodes of ``kind`` with the camera, in ``workers`` processes (each with its own
    scene; lavapipe renders a frame in one thread at a time, so two processes on two cores render about
    twice as many frames per second as one)."""
    from dataclasses import replace

    bd.prepare_rendered_cache(out, a)
    todo = bd.missing(out, a, rendered=True, kinds=(kind,))
    if not todo:
        return {"seconds": 0.0, "episodes": 0}
    t0 = time.perf_counter()
    bd.run_in_processes(out, replace(a, workers=workers), True, todo)
    return {"seconds": round(time.perf_counter() - t0, 2), "episodes": len(todo)}


def _limited(a: bd.BenchmarkArgs, kind: str, n: int) -> bd.BenchmarkArgs:
    """``a`` with ``kind``'s count cut to ``n`` (the other kind is not replayed)."""
    from dataclasses import replace

    return replace(a, rollouts=n) if kind == "rollout" else replace(a, experts=n)


def _write(out: Path, root: Path, repo_id: str, kind: str, n: int, image_size: int, progress: bool) -> None:
    from sim_eval.datagen.lerobot_writer import write_dataset
    from sim_eval.maniskill.episode_record import load_record
    from sim_eval.maniskill.features import FPS

    records = (load_record(bd.cache_path(out, kind, i, rendered=True)) for i in range(n))
    write_dataset(records, root, repo_id, FPS, image_size, total=n, progress=progress)
