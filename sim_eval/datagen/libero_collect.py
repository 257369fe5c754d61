"""Collect a LIBERO rollout dataset with a behaviour policy (any LeRobot checkpoint), the shape of the
paper's LIBERO-Long offline data (`app:libero-long-details`): every task x N rollouts, recorded as a
LeRobotDataset v3 with per-frame success and simulator state, plus ``ars_episodes.parquet`` (outcome per
episode, task, init state, seed).

    python -m sim_eval.datagen.libero_collect checkpoint=PATH/pretrained_model out=DIR [suite=libero_10]
        [rollouts=10] [tasks=all] [seed=0] [max_steps=0] [image_size=256] [workers=1]

Frames are what the policy saw (LeRobot's LIBERO processing: both cameras rotated 180 degrees, 8-D state
eef position + axis-angle + gripper), recorded before each action; the last frame has a zero action.
Simulator state per frame (``privileged.sim_state``, MuJoCo's flattened state, zero-padded to
``SIM_STATE_DIM`` with its length in ``privileged.sim_state_dim``) and the goal predicates with their
geometry (``privileged.goals``, :mod:`sim_eval.libero.goal_probe`) let ``curation=privileged`` score the
rollouts without a simulator (`app:privileged-progress`). Each
rollout is cached as it finishes (``DIR/cache``), so an interrupted collection resumes; the dataset is
(re)written from the cache at the end.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import ArsError
from ars.common.progress import progress_bar
from ars.scorers.goal_progress import GOAL_WIDTH, GOALS_FEATURE, MAX_GOALS
from sim_eval.libero import evaluate as ev
from sim_eval.libero.goal_probe import GoalProbe
from sim_eval.libero.runtime import prepare
from sim_eval.libero.settings import LiberoSettings, settings_args

SIM_STATE_DIM = 256
FPS = 20
CAMERAS = ("observation.images.image", "observation.images.image2")


def features(image_size: int) -> dict:
    img = {"dtype": "video", "shape": (image_size, image_size, 3), "names": ["height", "width", "channels"]}
    return {
        CAMERAS[0]: img,
        CAMERAS[1]: img,
        "observation.state": {"dtype": "float32", "shape": (8,), "names": None},
        "action": {"dtype": "float32", "shape": (7,), "names": None},
        "next.success": {"dtype": "bool", "shape": (1,), "names": None},
        "privileged.sim_state": {"dtype": "float32", "shape": (SIM_STATE_DIM,), "names": None},
        "privileged.sim_state_dim": {"dtype": "float32", "shape": (1,), "names": None},
        GOALS_FEATURE: {"dtype": "float32", "shape": (MAX_GOALS * GOAL_WIDTH,), "names": None},
    }


def _pad(x: np.ndarray, n: int) -> np.ndarray:
    if x.size > n:
        raise ValueError(f"simulator state has {x.size} values, more than the recorded {n}")
    out = np.zeros(n, np.float32)
    out[: x.size] = x
    return out


def cache_path(out: Path, job: ev.Job) -> Path:
    return out / "cache" / f"{ev.rollout_name(job)}.npz"


def _collect(job: ev.Job) -> Path:
    """Run one rollout in a worker initialised by ``evaluate._init`` and cache its arrays (npz)."""
    import torch
    from lerobot.envs.utils import preprocess_observation
    from lerobot.processor import LiberoProcessorStep, PolicyProcessorPipeline

    w = ev._WORKER
    size = w["image_size"]
    env = ev.vector_env(job)
    env_pre = PolicyProcessorPipeline(steps=[LiberoProcessorStep()])
    policy, pre, post = w["policy"], w["pre"], w["post"]
    cols: dict[str, list] = {k: [] for k in features(size)}
    try:
        policy.reset()
        obs, _ = env.reset(seed=[job.seed])
        inner = env.envs[0]._env
        task = env.call("task_description")[0]
        probe = GoalProbe(inner.env)
        success = False

        def record(o: dict, action: np.ndarray, ok: bool) -> None:
            for cam in CAMERAS:
                cols[cam].append((o[cam][0].permute(1, 2, 0).clamp(0, 1) * 255).round().byte().cpu().numpy())
            cols["observation.state"].append(o["observation.state"][0].cpu().numpy().astype(np.float32))
            cols["action"].append(np.asarray(action, np.float32))
            cols["next.success"].append(np.asarray([ok]))
            sim = np.asarray(inner.get_sim_state(), np.float32)
            cols["privileged.sim_state"].append(_pad(sim, SIM_STATE_DIM))
            cols["privileged.sim_state_dim"].append(np.asarray([sim.size], np.float32))
            cols[GOALS_FEATURE].append(probe.measure())

        for _ in range(w["max_steps"]):
            o = preprocess_observation(obs)
            o["task"] = [task]
            o = env_pre(o)
            seen = {k: v.clone() for k, v in o.items() if k in (*CAMERAS, "observation.state")}
            with torch.inference_mode():
                action = post(policy.select_action(pre(dict(o))))
            a = action.reshape(1, -1).cpu().numpy()
            record(seen, a[0], success)
            obs, _, terminated, truncated, info = env.step(a)
            success = bool(np.asarray(info.get("is_success", [False])).any()) or success
            if success or bool(terminated[0]) or bool(truncated[0]):
                break
        o = env_pre({**preprocess_observation(obs), "task": [task]})
        record(o, np.zeros(7, np.float32), success)
    finally:
        env.close()
    meta = {**job.__dict__, "task": task, "success": success, "goals": probe.goals}
    path = cache_path(Path(w["out"]), job)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez_compressed(
                f, meta=np.asarray(json.dumps(meta)), **{k: np.stack(v) for k, v in cols.items()}
            )

    return atomic.write_bytes_with(path, write)


def write_dataset(cached: list[Path], root: Path, repo_id: str, image_size: int) -> Path:
    """(Re)write the LeRobotDataset at ``root`` from cached rollouts, with the per-episode sidecar."""
    from sim_eval.datagen.dataset_writer import create_dataset

    feats = features(image_size)
    ds = create_dataset(root, repo_id, FPS, feats)
    rows = []
    for i, path in enumerate(progress_bar(cached, desc=f"writing {root.name}", unit="ep")):
        with np.load(path) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in feats}
        for k in range(len(arrays["action"])):
            ds.add_frame({**{key: arrays[key][k] for key in feats}, "task": meta["task"]})
        ds.save_episode()
        rows.append(
            {
                "episode_index": i,
                "source": "rollout",
                "outcome": "success" if meta["success"] else "failure",
                "instruction": meta["task"],
                "task_id": meta["task_id"],
                "init_state": meta["index"],
                "seed": meta["seed"],
            }
        )
    ds.finalize()
    atomic.write_parquet(root / "ars_episodes.parquet", pd.DataFrame(rows))
    return root


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    spec = {
        "checkpoint": Arg(str, help="the behaviour policy: a LeRobot pretrained_model folder"),
        "out": Arg(str, help="output folder: dataset/ and cache/"),
        **settings_args(rollouts=10, seed=0, what="collection", videos=False),
        "workers": Arg(int, 1, "worker processes"),
        "repo_id": Arg(str, "ars_learn/libero_rollouts", "dataset repo id"),
    }
    a = parse_or_exit(argv, spec, "python -m sim_eval.datagen.libero_collect checkpoint=PATH out=DIR [...]")
    ckpt, out = Path(a["checkpoint"]), Path(a["out"])
    problem = ev.checkpoint_problem(ckpt)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    try:
        s = LiberoSettings.from_args(a)  # no videos: the dataset records every frame
        jobs = ev.plan(s.suite.n_tasks, s.tasks, s.rollouts, s.seed)
        prepare()  # LIBERO missing: a named error now, not a traceback from a worker
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    todo = [j for j in jobs if not cache_path(out, j).is_file()]
    bar = progress_bar(
        total=len(jobs),
        initial=len(jobs) - len(todo),
        desc="collecting",
        unit="rollout",
    )
    ev.run_each(todo, _collect, s.initargs(ckpt, out), a["workers"], bar)
    bar.close()
    root = write_dataset([cache_path(out, j) for j in jobs], out / "dataset", a["repo_id"], s.image_size)
    table = pd.read_parquet(root / "ars_episodes.parquet")
    n_ok = int((table.outcome == "success").sum())
    print(f"{len(table)} rollouts ({n_ok} success, {len(table) - n_ok} failure) -> {root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
