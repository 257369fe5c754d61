"""Generate the semantic-mismatch benchmark (`app:semantic-mismatch-details`).

    python -m sim_eval.datagen.mismatch_data out=data/mismatch [size=500] [seed=0] [frames=32]
        [image_size=256] [approach_threshold=0.08] [max_attempts=20]

Each pair is one expert pick-and-place video in a randomised scene (table and floor appearance, lights,
camera jitter) with two of the 25 object types, verified from privileged state (expert success, the
gripper never within ``approach_threshold`` metres of the other object, which never moves); a failed
attempt is discarded and the pair redrawn. Writes ``out/dataset`` (LeRobotDataset v3, one episode per
pair, task = the correct instruction, with ``ars_episodes.parquet``), ``out/pairs.parquet`` (pair_id,
episode_index, correct_instruction, mismatch_instruction, target_object, mismatch_object, frames, ...)
and ``out/manifest.json`` last. Seeded and reproducible; each pair is cached as it finishes
(``out/.pairs``), so an interrupted run resumes, and a larger ``size`` later only adds pairs.
"""

from __future__ import annotations

import json
import re
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import ArsError
from ars.common.progress import progress_bar

GENERATOR_VERSION = 1  # bump when the scene, expert, verification or recording change what is produced
REPO_ID = "ars_learn/semantic_mismatch"
FPS = 10


class GenerateError(ArsError, ValueError):
    pass


def settings(a: dict) -> dict:
    """What determines a pair's content (the cache key)."""
    keys = ("seed", "frames", "image_size", "approach_threshold")
    return {"generator_version": GENERATOR_VERSION, **{k: a[k] for k in keys}}


def pair_path(out: Path, pair_id: int) -> Path:
    return Path(out) / ".pairs" / f"pair_{pair_id:05d}.npz"


def _check_cache(out: Path, key: dict) -> None:
    path = Path(out) / ".pairs" / "settings.json"
    if path.is_file():
        old = json.loads(path.read_text())
        if old != key:
            diff = {k: (old.get(k), v) for k, v in key.items() if old.get(k) != v}
            raise GenerateError(
                f"{out} holds pairs generated with other settings {diff} (old, new); use another out= "
                f"or delete {path.parent}"
            )
    else:
        atomic.write_json(path, key)


def generate_pair(env, a: dict, pair_id: int) -> Path:
    """Draw attempts of ``pair_id`` until one passes verification; cache it (npz, atomic)."""
    from sim_eval.maniskill.scene import CAMERA_EYE, CAMERA_TARGET
    from sim_eval.mismatch.pairs import pair_spec
    from sim_eval.mismatch.simulate import Rejected, simulate_pair

    rejected: list[str] = []
    for attempt in range(a["max_attempts"]):
        spec = pair_spec(a["seed"], pair_id, attempt, CAMERA_EYE, CAMERA_TARGET)
        try:
            arrays, facts = simulate_pair(env, spec, a["frames"], a["approach_threshold"])
        except Rejected as e:
            rejected.append(str(e))
            continue
        return _save(pair_path(a["out"], pair_id), {**spec.row(), **facts, "rejected": rejected}, arrays)
    raise GenerateError(f"pair {pair_id}: no attempt in {a['max_attempts']} passed ({rejected[-1]})")


def _save(path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> Path:
    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez_compressed(f, __meta__=np.asarray(json.dumps(meta)), **arrays)

    return atomic.write_bytes_with(path, write)


def _records(out: Path, n: int):
    from sim_eval.maniskill.episode_record import EpisodeMeta, EpisodeRecord

    for i in range(n):
        with np.load(pair_path(out, i), allow_pickle=False) as z:
            meta = json.loads(str(z["__meta__"]))
            arrays = {k: z[k] for k in z.files if k != "__meta__"}
        yield EpisodeRecord(
            arrays,
            EpisodeMeta(
                "demo",
                int(meta["reset_seed"]),
                meta["correct_instruction"],
                meta["target_object"],
                meta["mismatch_object"],
                "",
                "success",
            ),
        )


def _pair_rows(out: Path, n: int) -> list[dict]:
    rows = []
    for i in range(n):
        with np.load(pair_path(out, i), allow_pickle=False) as z:
            m = json.loads(str(z["__meta__"]))
        rows.append(
            {
                "pair_id": i,
                "episode_index": i,
                "correct_instruction": m["correct_instruction"],
                "mismatch_instruction": m["mismatch_instruction"],
                "target_object": m["target_object"],
                "mismatch_object": m["mismatch_object"],
                "frames": m["frames"],
                "control_steps": m["control_steps"],
                "closest_approach_m": m["closest_approach_m"],
                "attempts": m["attempt"] + 1,
                "rejections": json.dumps(m["rejected"]),
                "reset_seed": m["reset_seed"],
            }
        )
    return rows


def build(a: dict) -> dict:
    """Generate missing pairs and (re)write the dataset, pairs table and manifest; returns the manifest."""
    out = Path(a["out"])
    key = settings(a)
    manifest_path = out / "manifest.json"
    if manifest_path.is_file():
        m = json.loads(manifest_path.read_text())
        if m.get("settings") == key and m.get("size") == a["size"] and (out / "dataset").is_dir():
            return m
    _check_cache(out, key)
    manifest_path.unlink(missing_ok=True)
    todo = [i for i in range(a["size"]) if not pair_path(out, i).is_file()]
    t0 = time.perf_counter()
    if todo:
        from sim_eval.maniskill.scene import make_env

        env = make_env(a["image_size"], catalogue="benchmark")
        try:
            bar = progress_bar(
                total=a["size"],
                initial=a["size"] - len(todo),
                desc="mismatch pairs",
                unit="pair",
            )
            for i in todo:
                generate_pair(env, a, i)
                bar.update(1)
            bar.close()
        finally:
            env.close()
    t1 = time.perf_counter()
    from sim_eval.datagen.lerobot_writer import write_dataset
    from sim_eval.mismatch.simulate import EXTRA_FEATURES

    extra = {
        k: {"dtype": "bool" if k.startswith("next.") else "float32", "shape": shape, "names": None}
        for k, shape in EXTRA_FEATURES.items()
    }
    write_dataset(
        _records(out, a["size"]), out / "dataset", REPO_ID, FPS, a["image_size"], a["size"], True, extra
    )
    rows = _pair_rows(out, a["size"])
    atomic.write_parquet(out / "pairs.parquet", pd.DataFrame(rows))
    reasons = Counter(re.sub(r"\d+\.\d+ m", "d m", r) for row in rows for r in json.loads(row["rejections"]))
    manifest = {
        "settings": key,
        "size": a["size"],
        "samples": 2 * a["size"],
        "mean_frames": float(np.mean([r["frames"] for r in rows])) if rows else None,
        "object_types": len({r["target_object"] for r in rows} | {r["mismatch_object"] for r in rows}),
        "discarded_attempts": dict(reasons),
        "seconds": {"simulate": round(t1 - t0, 1), "write": round(time.perf_counter() - t1, 1)},
        "dataset": str(out / "dataset"),
        "pairs": str(out / "pairs.parquet"),
    }
    atomic.write_json(manifest_path, manifest)
    return manifest


SPEC = {
    "out": Arg(str, "data/mismatch", "output folder"),
    "size": Arg(int, 500, "pairs (two samples each)"),
    "seed": Arg(int, 0, "benchmark seed"),
    "frames": Arg(int, 32, "recorded frames per video (about)"),
    "image_size": Arg(int, 256, "camera resolution"),
    "approach_threshold": Arg(float, 0.08, "metres the gripper must keep from the mismatch object"),
    "max_attempts": Arg(int, 20, "draws per pair before giving up"),
}


def main(argv: list[str]) -> int:
    a = parse_or_exit(argv, SPEC, "python -m sim_eval.datagen.mismatch_data out=DIR [size=500] [...]")
    if a["size"] < 1 or a["frames"] < 2 or a["max_attempts"] < 1 or a["approach_threshold"] < 0:
        print(
            "error: need size >= 1, frames >= 2, max_attempts >= 1, approach_threshold >= 0", file=sys.stderr
        )
        return 2
    try:
        m = build(a)
    except GenerateError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(
        f"{m['size']} pairs ({m['samples']} samples), {m['mean_frames']:.1f} frames on average, "
        f"{m['object_types']} object types -> {m['dataset']}, {m['pairs']}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
