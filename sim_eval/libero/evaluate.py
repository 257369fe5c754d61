"""Evaluate one LeRobot checkpoint on a LIBERO suite: every task x N rollouts, resumable, in parallel.

    python -m sim_eval.libero.evaluate checkpoint=PATH/pretrained_model out=DIR [suite=libero_10]
        [rollouts=100] [tasks=all|0,3] [workers=1] [seed=1000] [max_steps=0] [videos=2]
        [method=NAME train_seed=K step=N] [image_size=256]

Rollouts run through LeRobot's own LIBERO environment and rollout loop (``lerobot.envs.libero``,
``lerobot.scripts.lerobot_eval.rollout``): rollout i of a task starts from benchmark init state i mod 50,
10 wait steps that do not count, at most the suite's control steps (520 for libero_10; ``max_steps``
overrides, 0 = the suite's), action chunks as the policy executes them, so a LeRobot π0.5 LIBERO
checkpoint runs unchanged. Each rollout's result is written to ``out/step_<step>/rollouts/`` as it
finishes (videos to ``out/step_<step>/videos/``); a rerun skips finished ones. The checkpoint result goes
to ``out/step_<step>.json`` in the layout
``python -m sim_eval.aggregate`` reads (``method``, ``seed``, ``step``, ``task_success``,
``mean_success``), so sweeps write ``<results>/<method>/seed_<k>/``. Workers are spawned processes
(EGL contexts do not survive fork). Rates are fractions 0..1.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.config import ConfigError
from ars.common.errors import ArsError
from ars.common.hold import hold_point
from ars.common.progress import progress_bar
from sim_eval.libero.runtime import prepare
from sim_eval.libero.settings import LiberoSettings, check_tasks, settings_args
from sim_eval.libero.settings import parse_tasks as parse_tasks  # the commands' and the stage's name for it
from sim_eval.libero.suites import Suite


@dataclass(frozen=True)
class Job:
    task_id: int
    index: int  # rollout index within the task: init state index mod 50
    seed: int


def plan(n_tasks: int, tasks: list[int] | None, rollouts: int, seed: int) -> list[Job]:
    """Every (task, rollout) of the evaluation; seeds are ``seed + 1000 * task + index`` (pure). Task ids
    outside 0..n_tasks-1 raise ConfigError."""
    check_tasks(tasks, n_tasks)
    ids = list(range(n_tasks)) if tasks is None else tasks
    return [Job(t, i, seed + 1000 * t + i) for t in ids for i in range(rollouts)]


def rollout_name(job: Job) -> str:
    """The file stem of a rollout's outputs (results, videos, caches)."""
    return f"task{job.task_id:02d}_ep{job.index:03d}"


def result_path(out: Path, job: Job) -> Path:
    return Path(out) / "rollouts" / f"{rollout_name(job)}.json"


def checkpoint_problem(ckpt: Path) -> str | None:
    if not (Path(ckpt) / "config.json").is_file():
        return f"checkpoint={ckpt} has no config.json (give a pretrained_model folder)"
    return None


def summarize(results: list[dict]) -> dict:
    """Per-task success (keyed by instruction) and their mean (pure)."""
    by_task: dict[str, list[bool]] = {}
    for r in sorted(results, key=lambda r: (r["task_id"], r["index"])):
        by_task.setdefault(r["task"], []).append(bool(r["success"]))
    rates = {t: sum(v) / len(v) for t, v in by_task.items()}
    return {
        "task_success": rates,
        "mean_success": sum(rates.values()) / len(rates) if rates else None,
        "n_rollouts": len(results),
    }


_WORKER: dict[str, Any] = {}


def _init(
    checkpoint: str, suite: str, image_size: int, max_steps: int, videos: int, out: str, threads: int = 0
) -> None:
    """Set up this process to run rollouts of ``checkpoint`` (``_run`` / ``run_block``). ``threads`` > 0
    caps the CPU threads of this worker (torch's intra-op pool and, unless set already, Mesa llvmpipe's
    ``LP_NUM_THREADS``, read when the first GL context is made), so that several workers on one machine
    do not oversubscribe its cores; 0 leaves both libraries their defaults (all cores)."""
    import os

    if threads > 0:
        import torch

        os.environ.setdefault("LP_NUM_THREADS", str(threads))
        torch.set_num_threads(threads)
    from sim_eval.libero.runtime import prepare

    prepare()
    from libero.libero import benchmark

    from sim_eval.maniskill.policy_rollout import load_policy

    policy, pre, post = load_policy(Path(checkpoint))
    _WORKER.update(
        policy=policy,
        pre=pre,
        post=post,
        suite=benchmark.get_benchmark_dict()[suite](),
        suite_name=suite,
        image_size=image_size,
        max_steps=max_steps,
        videos=videos,
        out=Path(out),
    )


def vector_env(job: Job) -> Any:
    """A one-env vector env (LeRobot's LIBERO env) starting at ``job``'s init state, in a worker set up by
    ``_init``. Each reset moves it to the next init state (LiberoEnv's stride is its ``n_envs``, 1 here),
    so one env serves the consecutive rollouts of a block; every reset is a hard reset (the model is
    rebuilt), as for a new env, but the first reset's two extra rebuilds are paid once per block."""
    import gymnasium as gym
    from lerobot.envs.libero import LiberoEnv

    w = _WORKER
    size = w["image_size"]

    def make() -> LiberoEnv:
        return LiberoEnv(
            w["suite"],
            job.task_id,
            w["suite_name"],
            episode_length=w["max_steps"],
            obs_type="pixels_agent_pos",
            observation_width=size,
            observation_height=size,
            episode_index=job.index,
        )

    return gym.vector.SyncVectorEnv([make])


def consecutive(jobs: list[Job], size: int) -> list[list[Job]]:
    """``jobs`` cut into runs of at most ``size`` consecutive rollouts of one task, in order (pure)."""
    out: list[list[Job]] = []
    for job in jobs:
        last = out[-1] if out else None
        if last and job.task_id == last[-1].task_id and job.index == last[-1].index + 1 and len(last) < size:
            last.append(job)
        else:
            out.append([job])
    return out


def block_size(n_jobs: int, workers: int, cap: int = 10) -> int:
    """Rollouts per block for ``workers`` local workers: at most ``cap`` (one env serves a block, so
    bigger blocks rebuild fewer envs), and no more than an even share per worker (pure)."""
    if workers <= 1:
        return cap
    return max(1, min(cap, -(-n_jobs // workers)))


def run_block(jobs: list[Job], skip_finished: bool = False) -> list[dict]:
    """Run consecutive rollouts of one task (``consecutive``) on one env, in a worker set up by ``_init``;
    each result file is written as its rollout finishes. ``skip_finished``: rollouts that already have
    their file are read back instead (an earlier attempt of this block ran them); the rest go on, each
    run of consecutive ones on one env."""
    w = _WORKER
    out: dict[Job, dict] = {}
    todo = []
    for j in jobs:
        path = result_path(w["out"], j)
        if skip_finished and path.is_file():
            out[j] = json.loads(path.read_text())
        else:
            todo.append(j)
    for run in consecutive(todo, len(todo) or 1):
        env = vector_env(run[0])
        try:
            for j in run:
                out[j] = _run(j, env)
        finally:
            env.close()
    return [out[j] for j in jobs]


def run_each(jobs: list[Job], fn: Any, initargs: tuple, workers: int, bar: Any) -> dict[Job, Any]:
    """``fn(job)`` for every job, in this process (workers <= 1) or in spawned workers set up by
    ``_init(*initargs)`` (EGL contexts do not survive fork); ``bar`` advances per finished job."""
    out: dict[Job, Any] = {}
    if not jobs:
        return out
    if workers <= 1:
        _init(*initargs)
        for j in jobs:
            out[j] = fn(j)
            bar.update(1)
        return out
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init, initargs=initargs) as ex:
        futures = {ex.submit(fn, j): j for j in jobs}
        for f in as_completed(futures):
            out[futures[f]] = f.result()
            bar.update(1)
    return out


def run_jobs(jobs: list[Job], initargs: tuple, workers: int, bar: Any) -> dict[Job, Any]:
    """Every job's result, run in blocks of consecutive rollouts (one env each), in this process
    (workers <= 1) or in spawned workers set up by ``_init(*initargs, threads)`` (EGL contexts do not
    survive fork), each worker capped to its share of the cores; ``bar`` advances per finished block."""
    out: dict[Job, Any] = {}
    if not jobs:
        return out
    blocks = consecutive(jobs, block_size(len(jobs), workers))
    if workers <= 1:
        _init(*initargs)
        for b in blocks:
            out.update(zip(b, run_block(b), strict=True))
            bar.update(len(b))
        return out
    import multiprocessing as mp
    import os
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = mp.get_context("spawn")
    threads = max(1, len(os.sched_getaffinity(0)) // workers)  # the cores this process may use (Slurm)
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init, initargs=(*initargs, threads)) as ex:
        futures = {ex.submit(run_block, b): b for b in blocks}
        for f in as_completed(futures):
            b = futures[f]
            out.update(zip(b, f.result(), strict=True))
            bar.update(len(b))
    return out


def _run(job: Job, env: Any = None) -> dict:
    """One rollout of ``job`` on ``env`` (a ``vector_env`` whose next reset is ``job``'s init state), or
    on a new env closed afterwards; writes its result file (and video) atomically."""
    import numpy as np
    from lerobot.processor import LiberoProcessorStep, PolicyProcessorPipeline
    from lerobot.scripts.lerobot_eval import rollout

    w = _WORKER
    own = env is None
    if own:
        env = vector_env(job)
    frames: list[np.ndarray] = []
    record = job.index < w["videos"]
    try:
        ret = rollout(
            env,
            w["policy"],
            PolicyProcessorPipeline(steps=[LiberoProcessorStep()]),
            PolicyProcessorPipeline(steps=[]),
            w["pre"],
            w["post"],
            seeds=[job.seed],
            render_callback=(lambda e: frames.append(np.asarray(e.call("render")[0]))) if record else None,
        )
        task = env.call("task_description")[0]
    finally:
        if own:
            env.close()
    success = bool(ret["success"].any())
    done = ret["done"][0].cpu().numpy()
    steps = int(np.argmax(done) + 1) if done.any() else int(done.size)
    result = {**job.__dict__, "task": task, "success": success, "steps": steps, "video": None}
    if frames:
        from sim_eval.maniskill.policy_rollout import write_video

        video = w["out"] / "videos" / f"{rollout_name(job)}.mp4"
        result["video"] = str(write_video(frames, video, fps=20))
    atomic.write_json(result_path(w["out"], job), result)
    hold_point("libero.rollout_written")
    return result


def evaluate(
    checkpoint: Path, work: Path, settings: LiberoSettings, workers: int, progress: bool = True
) -> list[dict]:
    """Run the unfinished rollouts of one checkpoint into ``work`` (``rollouts/``, ``videos/``) with
    ``workers`` local processes; returns every rollout result (finished earlier or now)."""
    s = settings
    jobs = plan(s.suite.n_tasks, s.tasks, s.rollouts, s.seed)
    done = {j: json.loads(result_path(work, j).read_text()) for j in jobs if result_path(work, j).is_file()}
    todo = [j for j in jobs if j not in done]
    bar = progress_bar(
        total=len(jobs),
        initial=len(done),
        desc=f"LIBERO {s.suite.name}",
        unit="rollout",
        disable=not progress,
    )
    done.update(run_jobs(todo, s.initargs(checkpoint, work), workers, bar))
    bar.close()
    return [done[j] for j in jobs]


def evaluate_checkpoint(
    checkpoint: Path,
    out: Path,
    settings: LiberoSettings,
    *,
    workers: int,
    method: str,
    train_seed: int,
    step: int,
    extra: dict | None = None,
    progress: bool = True,
) -> tuple[dict, Path]:
    """Evaluate one checkpoint into ``out/step_<step>.json`` (rollouts under ``out/step_<step>/``) and
    return (result, path). A finished result of the same checkpoint is returned as is; one that belongs
    to another checkpoint raises ConfigError (a results folder reused by a different run)."""
    path = Path(out) / f"step_{step}.json"
    old = finished_result(path, checkpoint)
    if old is not None:
        return old, path
    results = evaluate(checkpoint, Path(out) / f"step_{step}", settings, workers, progress)
    s = settings
    return write_result(path, results, checkpoint, s.suite, s.seed, method, train_seed, step, extra)


def finished_result(path: Path, checkpoint: Path) -> dict | None:
    """The checkpoint result in ``path`` when there is one; raises ConfigError (a ValueError) when it is
    the result of another checkpoint (a results folder reused by a different run)."""
    if not path.is_file():
        return None
    old = json.loads(path.read_text())
    if Path(old.get("checkpoint", "")).resolve() != Path(checkpoint).resolve():
        raise ConfigError(
            f"{path} holds the result of another checkpoint ({old.get('checkpoint')}); give this run "
            "a results folder of its own"
        )
    return old


def write_result(
    path: Path,
    results: list[dict],
    checkpoint: Path,
    suite: Suite,
    seed: int,
    method: str,
    train_seed: int,
    step: int,
    extra: dict | None = None,
) -> tuple[dict, Path]:
    """Write a checkpoint's result (``python -m sim_eval.aggregate``'s layout) atomically; (result, path)."""
    summary = {
        "method": method,
        "seed": train_seed,
        "step": step,
        **summarize(results),
        "checkpoint": str(checkpoint),
        "suite": suite.name,
        "eval_seed": seed,
        **(extra or {}),
    }
    return summary, atomic.write_json(path, summary)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    spec = {
        "checkpoint": Arg(str, help="a LeRobot pretrained_model folder"),
        "out": Arg(str, help="output folder (results per rollout, step_<n>.json)"),
        **settings_args(rollouts=100, seed=1000, what="evaluation"),
        "workers": Arg(int, 1, "worker processes"),
        "method": Arg(str, "policy", "method name for the result file"),
        "train_seed": Arg(int, 0, "training seed for the result file"),
        "step": Arg(int, -1, "checkpoint step for the result file; -1 = from the path"),
    }
    a = parse_or_exit(argv, spec, "python -m sim_eval.libero.evaluate checkpoint=PATH out=DIR [...]")
    ckpt = Path(a["checkpoint"])
    problem = checkpoint_problem(ckpt)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    try:
        settings = LiberoSettings.from_args(a)
        prepare()  # LIBERO missing: a named error now, not a traceback from a worker
        summary, path = evaluate_checkpoint(
            ckpt,
            Path(a["out"]),
            settings,
            workers=a["workers"],
            method=a["method"],
            train_seed=a["train_seed"],
            step=a["step"] if a["step"] >= 0 else _step_of(ckpt),
        )
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"mean success {summary['mean_success']:.3f} over {summary['n_rollouts']} rollouts -> {path}")
    return 0


def _step_of(ckpt: Path) -> int:
    for part in reversed(ckpt.resolve().parts):
        if part.isdigit():
            return int(part)
    return 0


if __name__ == "__main__":
    sys.exit(main())
