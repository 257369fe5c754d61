"""Benchmark (issue 29): each part of the curation benchmark beside its target and the limit it is held to.

    .venv/bin/python bench/bench_grid_speed.py [--data data/benchmark] [--states 10] [--train-steps 400]

In one process, one after the other on one core (OMP_NUM_THREADS=1, as a grid job runs):
- limit, pinned: the unrendered scene (``make_env(64)``, its defaults) stepped with a zero action from
  bank states, no policy, resets not timed: control steps/s;
- evaluation: ``run_states`` (the grid's code) with an MLP chunk checkpoint on the bank's states, resets
  and policy included: env steps/s, target >= 180 and >= 80 % of the limit;
- limit, pinned: the bare network (MLP chunk policy, batch 256): forward + backward + gradient clip + AdamW
  on one preprocessed batch, steps/s;
- training loop: ``policy.trainer.train`` (sampling, batch assembly, preprocessing, logging, two
  checkpoints, as a job's 6,000 steps) on every chunk of the rollouts, steps/s, target >= 85 % of the bare
  network;
- data generation: ``run_episodes`` (the generator's code, one process) on the benchmark's mix (as many
  expert episodes as behaviour rollouts), episodes/s, target >= 3; rendering: ms per frame at 64 px (the
  recorder's own split);
- whole runs, read from the files the last runs wrote (``<out>/timing.json`` of ``make benchmark``):
  wall time, target <= 16 min; the grid's idle core share, target <= 10 %.
``--data`` is the benchmark data (its rollouts and test bank); without it, a small set is generated in a
temporary folder first (40 rollouts, 10 expert episodes, 20 test states).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

TARGETS = {
    "eval_steps_per_s": 180.0,
    "eval_of_limit": 0.80,
    "train_of_bare": 0.85,
    "data_episodes_per_s": 3.0,
    "benchmark_minutes": 16.0,
    "idle_share": 0.10,
}
ENV_STATE_KEYS = [
    "privileged.object_pos - privileged.tcp_pos",
    "privileged.goal_pos - privileged.object_pos",
    "privileged.other_pos - privileged.tcp_pos",
    "privileged.goal_pos - privileged.tcp_pos",
    "privileged.object_quat",
]
BATCH = 256
HORIZON = 10


def _data(path: str | None, tmp: Path) -> Path:
    from sim_eval.datagen.benchmark_data import BenchmarkArgs, build

    if path:
        if not (Path(path) / "manifest.json").is_file():
            raise SystemExit(
                f"error: no benchmark data at {path} (no manifest.json); run make benchmark or drop --data"
            )
        return Path(path)
    out = tmp / "data"
    print(f"generating a small benchmark data set at {out} (40 rollouts, 10 experts) ...", flush=True)
    build(BenchmarkArgs(out=out, rollouts=40, experts=10, dev=5, test=20, progress=False))
    return out


def scene_limit(states: list[int], steps: int = 120) -> float:
    """Pinned: control steps/s of ``make_env(64)`` stepped with a zero action (resets not timed)."""
    from sim_eval.maniskill.heap import freeze_set_up_heap
    from sim_eval.maniskill.scene import make_env

    env = make_env(64)
    freeze_set_up_heap()
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    spent, n = 0.0, 0
    for seed in states:
        env.reset(seed=seed, options={"reconfigure": True})
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(zero)
        spent += time.perf_counter() - t0
        n += steps
    env.close()
    return n / spent


def _pools_and_chunks(data: Path):
    import pandas as pd

    from policy.chunk_pools import ChunkPools
    from policy.state_chunks import StateChunks, load_columns

    root = data / "rollouts"
    cols = load_columns("ars_learn/benchmark_rollouts", root, "observation.state", ENV_STATE_KEYS)
    rows = [
        (e, t, True, "rollout", "r", e)
        for e, n in enumerate(cols.lengths.tolist())
        for t in range(max(n - 1, 1))
    ]
    names = ["episode_index", "frame_index", "kept", "source", "dataset", "dataset_episode_index"]
    pools = ChunkPools.from_selection(pd.DataFrame(rows, columns=names))
    return pools, StateChunks({"r": cols}, HORIZON)


def _built(chunks):
    import torch

    from policy.build import build_policy
    from policy.state_chunks import ENV_STATE, STATE

    c = chunks.columns["r"]
    dims = {STATE: c.state.shape[1], ENV_STATE: c.env_state.shape[1], "action": c.action.shape[1]}
    torch.manual_seed(0)
    params = {"n_action_steps": 5, "hidden_dims": [256, 256, 256], "loss": "l1", "lr": 1e-3}
    return build_policy("mlp_chunk", HORIZON, dims, chunks.stats(), params)


def bare_network(pools, chunks, steps: int) -> float:
    """Pinned: steps/s of forward + backward + clip + AdamW on one preprocessed batch of ``BATCH``."""
    import torch

    from policy.sampler import StratifiedSampler
    from policy.trainer import _next_batch

    built = _built(chunks)
    policy = built.policy
    sampler = StratifiedSampler(pools.sizes(), {"rollout": 1.0}, seed=0)
    batch = built.preprocessor(_next_batch(sampler, pools, chunks, BATCH, {"demo": 0, "rollout": 0}))
    optimizer = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    policy.train()
    for i in range(steps + 20):
        if i == 20:  # warm-up steps not timed
            t0 = time.perf_counter()
        loss, _ = policy(batch)
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
        optimizer.step()
    return steps / (time.perf_counter() - t0)


def training_loop(pools, chunks, steps: int, out: Path) -> tuple[float, Path]:
    """The trainer's steps/s (its own wall time: the loop and two checkpoints, as a benchmark job writes) and
    the last checkpoint."""
    from policy.trainer import TrainSettings, train

    settings = TrainSettings(steps, BATCH, steps // 2, 0, {"rollout": 1.0}, progress=False)
    s = train(out, _built(chunks), pools, chunks, settings)
    return steps / s["wall_time_s"], out / "checkpoints" / f"{steps:06d}" / "pretrained_model"


def evaluation(ckpt: Path, states: list[tuple[int, int]], out: Path) -> tuple[float, float]:
    """(env steps/s of ``run_states`` on ``states``: resets, observation, policy and success included;
    steps/s of the scene's own ``env.step`` within it, under the policy's actions)."""
    from sim_eval.maniskill.checkpoint_eval import LoadedPolicy, run_states
    from sim_eval.maniskill.scene import make_env

    env = make_env(64)
    stepping = [0.0, 0]
    step = env.step

    def timed_step(action):
        t0 = time.perf_counter()
        out = step(action)
        stepping[0] += time.perf_counter() - t0
        stepping[1] += 1
        return out

    env.step = timed_step
    t = run_states(env, LoadedPolicy.load(ckpt), states, out, "observation.state", ENV_STATE_KEYS, 120)
    env.close()
    return t["env_steps"] / t["seconds"], stepping[1] / stepping[0]


def data_generation(out: Path, episodes: int) -> tuple[float, float]:
    """(episodes/s state-only through ``run_episodes``, less its once-per-process scene set-up; ms per
    rendered frame at 64 px, the recorder's render time)."""
    from sim_eval.datagen import benchmark_data as bd
    from sim_eval.maniskill.rollout import simulate_plan
    from sim_eval.maniskill.scene import make_env

    a = bd.BenchmarkArgs(out=out, rollouts=episodes, experts=episodes, progress=False, workers=1)
    bd._prepare_cache(out, {"bench": 1}, rendered=False)
    # the benchmark's mix: as many expert episodes as behaviour rollouts, interleaved
    todo = [(kind, i) for i in range(episodes // 2) for kind in ("rollout", "expert")]
    t0 = time.perf_counter()
    bd.run_episodes(out, a, False, [])  # the process's set-up (scene, heap freeze), paid once per process
    t1 = time.perf_counter()
    bd.run_episodes(out, a, False, todo)
    t2 = time.perf_counter()
    eps = len(todo) / ((t2 - t1) - (t1 - t0))
    env = make_env(64)
    render = frames = 0.0
    for i in range(3):
        s = bd.episode_seed(0, "rollout", i)
        make_plan, label = bd.plan_for("rollout", s)
        record, timing = simulate_plan(env, "rollout", s, make_plan, label, render=True)
        if i:  # the first episode warms the renderer up
            render += timing["render"]
            frames += record.num_frames
    env.close()
    return eps, 1000 * render / frames


def _row(name: str, value: float, unit: str, target: str, limit: str, ok: bool | None) -> str:
    verdict = {True: "met", False: "MISSED", None: "-"}[ok]
    return f"  {name:<28} {value:>9.1f} {unit:<11} target {target:<16} {limit:<30} {verdict}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None, help="benchmark data folder (default: a small temporary set)")
    parser.add_argument("--states", type=int, default=10, help="test-bank states to evaluate on")
    parser.add_argument("--train-steps", type=int, default=6000, help="the benchmark job's 6,000 by default")
    parser.add_argument("--episodes", type=int, default=20, help="episodes to simulate for the data rate")
    parser.add_argument("--timing", default="outputs/benchmark/timing.json", help="make benchmark's timing")
    args = parser.parse_args()
    if args.states < 1 or args.train_steps < 50 or args.episodes < 2:
        parser.error("need --states >= 1, --train-steps >= 50 and --episodes >= 2")
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        data = _data(args.data, tmp)
        bank = json.loads((data / "banks" / "test.json").read_text())
        states = [(int(s["id"]), int(s["seed"])) for s in bank["states"]][: args.states]
        limit = scene_limit([s for _, s in states[:5]])
        pools, chunks = _pools_and_chunks(data)
        bare = bare_network(pools, chunks, min(args.train_steps, 1500))
        loop, ckpt = training_loop(pools, chunks, args.train_steps, tmp / "train")
        ev, scene_in_eval = evaluation(ckpt, states, tmp / "eval")
        eps, ms_frame = data_generation(tmp / "gen", args.episodes)
    threads = os.environ["OMP_NUM_THREADS"]
    print(f"\nbench_grid_speed (1 process, OMP_NUM_THREADS={threads}, {os.cpu_count()} cores):")
    print(_row("limit: scene, zero action", limit, "steps/s", "(pinned)", "", None))
    t = TARGETS
    ok = ev >= t["eval_steps_per_s"] and ev >= t["eval_of_limit"] * limit
    print(
        _row(
            "evaluation (run_states)",
            ev,
            "steps/s",
            f">= {t['eval_steps_per_s']:.0f}, >= 80 %",
            f"{100 * ev / limit:.0f} % of the scene limit",
            ok,
        )
    )
    print(
        _row(
            "  its env.step alone",
            scene_in_eval,
            "steps/s",
            "(measured)",
            "the scene under the policy's actions",
            None,
        )
    )
    print(_row("limit: bare network b256", bare, "steps/s", "(pinned)", "", None))
    print(
        _row(
            "training loop b256",
            loop,
            "steps/s",
            ">= 85 % of bare",
            f"{100 * loop / bare:.0f} % of the bare network",
            loop >= t["train_of_bare"] * bare,
        )
    )
    print(
        _row(
            "data: state-only episodes", eps, "ep/s", ">= 3 per process", "", eps >= t["data_episodes_per_s"]
        )
    )
    print(_row("data: rendering 64 px", ms_frame, "ms/frame", "(measured)", "lavapipe, one thread", None))
    timing = Path(args.timing)
    if timing.is_file():
        tm = json.loads(timing.read_text())
        g = tm["grid"]
        print(f"  from {timing} (the last make benchmark that ran jobs):")
        print(
            _row(
                "make benchmark wall time",
                tm["total_s"] / 60,
                "min",
                "<= 16",
                f"data {tm['data_s']:.0f} s, grid {g['wall_s']:.0f} s",
                tm["total_s"] / 60 <= t["benchmark_minutes"],
            )
        )
        print(
            _row(
                "grid idle core time",
                100 * g["idle_share"],
                "%",
                "<= 10 %",
                f"{g['jobs']} jobs on {g['cores']} cores",
                g["idle_share"] <= t["idle_share"],
            )
        )
    else:
        print(f"  (no {timing}: run make benchmark for the wall-time and idle figures)")
    print("  reproduce: .venv/bin/python bench/bench_grid_speed.py [--data data/benchmark]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
