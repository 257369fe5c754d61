"""Benchmark: our LIBERO evaluator beside LeRobot's ``eval_policy``, like for like, in one run.

Every variant evaluates the same rollouts (libero_10 task ``task``, init states 0..R-1, seeds 1000+i,
``max_steps`` control steps at most, ``image_size``² cameras) of the same tiny random ACT (a TEST DOUBLE
policy, ``tests/sim_eval/tiny_libero_policy.py``), each in a fresh Python process, so start-up (imports,
policy load, env construction) is paid by every variant alike:

- ``ours w=1``: ``sim_eval.libero.evaluate`` with 1 worker (in-process), one env per rollout;
- ``ours w=2``: the same with 2 spawned worker processes;
- ``ray 2 actors``: ``sim_eval.libero.ray_sweep.run_all`` on a local Ray with 2 actors (blocks of R/2);
- ``lerobot``: ``lerobot.scripts.lerobot_eval.eval_policy`` on an R-env ``SyncVectorEnv`` in one process
  (one batched policy call per step for all envs; it steps every env until all are done).

Printed per variant: wall time of the whole process, the rollout phase alone where it can be split off
(``ours w=1`` and ``lerobot``: after imports, policy load and env construction), CPU seconds of the
process and its children, useful control steps/s (the rollouts' own steps until done, the same for every
variant since their outcomes agree: checked and printed), and the ratio LeRobot wall / ours wall
(>= 1.0: ours is at least as fast; target >= 1.0 at equal parallelism, i.e. ``ours w=1`` vs ``lerobot``,
both one process). The 1 -> 2 worker scaling is printed beside the single worker's CPU use (how much of
the second core one worker already takes), with the scaling the idle cores allow and the 80 % target.

    .venv/bin/python bench/bench_libero.py [rollouts=4] [max_steps=40] [image_size=128] [task=0]
        [lp_threads=N]   # LP_NUM_THREADS for Mesa's llvmpipe in every variant (default: Mesa's own)
        [variants=ours1,ours2,ray2,lerobot]
    .venv/bin/python bench/bench_libero.py profile=1 [rollouts=2]   # cProfile of ours w=1's rollouts
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.append(str(REPO / "tests" / "sim_eval"))

NAMES = {"ours1": "ours w=1", "ours2": "ours w=2", "ray2": "ray 2 actors", "lerobot": "lerobot"}


# ------------------------------------------------------------------------------------ child variants


def _jobs(a: dict):
    from sim_eval.libero.evaluate import plan

    return plan(10, [a["task"]], a["rollouts"], 1000)


def child_ours(a: dict, workers: int) -> dict:
    from sim_eval.libero import evaluate
    from sim_eval.libero.suites import get_suite

    suite = get_suite("libero_10")
    t0 = time.perf_counter()
    if workers > 1:
        from sim_eval.libero.settings import LiberoSettings

        settings = LiberoSettings(suite, a["rollouts"], [a["task"]], 1000, a["max_steps"], 0, a["image_size"])
        rs = evaluate.evaluate(Path(a["ckpt"]), Path(a["out"]), settings, workers, progress=False)
        return {"rollout_s": None, "results": rs, "setup_s": None, "total_s": time.perf_counter() - t0}
    args = (a["ckpt"], suite.name, a["image_size"], a["max_steps"], 0, a["out"])
    evaluate._init(*args)
    t1 = time.perf_counter()
    jobs = _jobs(a)  # as evaluate() runs them with 1 worker: blocks of consecutive rollouts, one env each
    rs = [
        r
        for b in evaluate.consecutive(jobs, evaluate.block_size(len(jobs), 1))
        for r in evaluate.run_block(b)
    ]
    t2 = time.perf_counter()
    return {"setup_s": t1 - t0, "rollout_s": t2 - t1, "results": rs, "total_s": t2 - t0}


def child_ray(a: dict) -> dict:
    from ars.common.config import compose
    from sim_eval.libero.checkpoint_eval import CheckpointEval
    from sim_eval.libero.ray_sweep import run_all
    from sim_eval.libero.settings import LiberoSettings
    from sim_eval.libero.suites import get_suite

    ray_cfg = compose(["ray.local_cpus=2", "ray.eval.actors=2", "ray.eval.num_cpus=1"]).ray
    t0 = time.perf_counter()
    settings = LiberoSettings(
        get_suite("libero_10"), a["rollouts"], [a["task"]], 1000, a["max_steps"], 0, a["image_size"],
        block=max(1, -(-a["rollouts"] // 2)),
    )  # fmt: skip
    item = CheckpointEval(Path(a["ckpt"]), Path(a["out"]), "bench", 0, 0)
    run_all(ray_cfg, settings, [item], progress=False)
    rs = [json.loads(p.read_text()) for p in sorted((item.work / "rollouts").glob("*.json"))]
    return {"setup_s": None, "rollout_s": None, "results": rs, "total_s": time.perf_counter() - t0}


def child_lerobot(a: dict) -> dict:
    t0 = time.perf_counter()
    import gymnasium as gym

    from sim_eval.libero.runtime import prepare

    prepare()
    from lerobot.envs.libero import LiberoEnv
    from lerobot.processor import LiberoProcessorStep, PolicyProcessorPipeline
    from lerobot.scripts.lerobot_eval import eval_policy
    from libero.libero import benchmark

    from sim_eval.maniskill.policy_rollout import load_policy

    suite = benchmark.get_benchmark_dict()["libero_10"]()
    policy, pre, post = load_policy(Path(a["ckpt"]))
    n, size = a["rollouts"], a["image_size"]

    def make(i):
        return lambda: LiberoEnv(
            suite, a["task"], "libero_10", episode_length=a["max_steps"], obs_type="pixels_agent_pos",
            observation_width=size, observation_height=size, episode_index=i, n_envs=n,
        )  # fmt: skip

    env = gym.vector.SyncVectorEnv([make(i) for i in range(n)])
    t1 = time.perf_counter()
    info = eval_policy(
        env,
        policy,
        PolicyProcessorPipeline(steps=[LiberoProcessorStep()]),
        PolicyProcessorPipeline(steps=[]),
        pre,
        post,
        n_episodes=n,
        start_seed=1000,
    )
    env.close()
    t2 = time.perf_counter()
    rs = [{"index": i, "success": bool(ep["success"])} for i, ep in enumerate(info["per_episode"])]
    return {"setup_s": t1 - t0, "rollout_s": t2 - t1, "results": rs, "total_s": t2 - t0}


def child(a: dict) -> None:
    v = a["child"]
    out = {"ours1": lambda: child_ours(a, 1), "ours2": lambda: child_ours(a, 2), "ray2": lambda: child_ray(a)}
    out["lerobot"] = lambda: child_lerobot(a)
    r = out[v]()
    print("RESULT " + json.dumps(r, default=str), flush=True)


# -------------------------------------------------------------------------------------------- parent


def _run_child(variant: str, a: dict, ckpt: Path, work: Path) -> dict:
    env = dict(os.environ)
    if a.get("lp_threads"):
        env["LP_NUM_THREADS"] = str(a["lp_threads"])
    args = [f"{k}={a[k]}" for k in ("rollouts", "max_steps", "image_size", "task")]
    cmd = [sys.executable, __file__, f"child={variant}", f"ckpt={ckpt}", f"out={work / variant}", *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode or not lines:
        raise SystemExit(f"{variant} failed (exit {proc.returncode}):\n{proc.stderr[-3000:]}")
    r = json.loads(lines[-1][len("RESULT ") :])
    r["wall_s"] = wall
    r["cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return r


def _fmt(x: float | None, unit: str = "s") -> str:
    return "    n/a" if x is None else f"{x:6.1f}{unit}"


def _profile(a: dict, ckpt: Path, work: Path) -> None:
    import cProfile
    import pstats

    from sim_eval.libero import evaluate
    from sim_eval.libero.suites import get_suite

    evaluate._init(str(ckpt), get_suite("libero_10").name, a["image_size"], a["max_steps"], 0, str(work))
    prof = cProfile.Profile()
    prof.enable()
    jobs = _jobs(a)
    for b in evaluate.consecutive(jobs, evaluate.block_size(len(jobs), 1)):
        evaluate.run_block(b)
    prof.disable()
    pstats.Stats(prof).strip_dirs().sort_stats("cumulative").print_stats(35)
    pstats.Stats(prof).strip_dirs().sort_stats("tottime").print_stats(25)


def main() -> None:
    a: dict = dict(x.split("=", 1) for x in sys.argv[1:])
    for k, d in (("rollouts", 4), ("max_steps", 40), ("image_size", 128), ("task", 0)):
        a[k] = int(a.get(k, d))
    if "child" in a:
        child(a)
        return
    from tiny_libero_policy import save_tiny_act

    variants = a.get("variants", "ours1,ours2,ray2,lerobot").split(",")
    with tempfile.TemporaryDirectory(prefix="bench_libero_") as d:
        ckpt = save_tiny_act(Path(d) / "000000" / "pretrained_model", image_size=a["image_size"])
        if a.get("profile"):
            _profile(a, ckpt, Path(d) / "profile")
            return
        print(
            f"{a['rollouts']} rollouts of libero_10 task {a['task']} (init states 0..{a['rollouts'] - 1}), "
            f"at most {a['max_steps']} control steps, {a['image_size']}² cameras, tiny random ACT (TEST "
            f"DOUBLE policy); {os.cpu_count()} CPUs; LP_NUM_THREADS={a.get('lp_threads', 'unset')}; "
            "every variant in a fresh process"
        )
        res = {v: _run_child(v, a, ckpt, Path(d)) for v in variants}
    steps = None
    if "ours1" in res:
        steps = sum(r["steps"] for r in res["ours1"]["results"])
    outcomes = {
        v: [bool(r["success"]) for r in sorted(x["results"], key=lambda r: r["index"])]
        for v, x in res.items()
    }
    agree = len({tuple(o) for o in outcomes.values()}) == 1
    print(
        f"{'variant':14s} {'wall':>7s} {'rollouts':>8s} {'CPU':>7s} {'cores':>5s} {'steps/s':>8s}  "
        "lerobot/ours wall"
    )
    base = res.get("lerobot")
    for v, r in res.items():
        sps = f"{steps / r['wall_s']:8.1f}" if steps else "     n/a"
        ratio = f"{base['wall_s'] / r['wall_s']:.2f}x" if base and v != "lerobot" else "---"
        print(
            f"{NAMES[v]:14s} {_fmt(r['wall_s'])} {_fmt(r['rollout_s'])} {_fmt(r['cpu_s'])} "
            f"{r['cpu_s'] / r['wall_s']:5.2f} {sps}  {ratio}"
        )
    print(f"per-rollout outcomes {'agree' if agree else 'DIFFER'} across variants: {outcomes}")
    if steps is not None:
        print(f"useful control steps (the rollouts' own, until done): {steps}")
    if base and "ours1" in res:
        o, lr = res["ours1"], base
        ok = lr["wall_s"] / o["wall_s"] >= 1.0
        print(
            f"equal parallelism (one process each): lerobot/ours wall {lr['wall_s'] / o['wall_s']:.2f}x "
            f"(target >= 1.0: {'PASS' if ok else 'FAIL'}); rollout phase alone "
            f"{lr['rollout_s'] / o['rollout_s']:.2f}x (ours {o['rollout_s']:.1f} s, "
            f"lerobot {lr['rollout_s']:.1f} s)"
        )
    if "ours1" in res and "ours2" in res:
        one, two = res["ours1"], res["ours2"]
        used = one["cpu_s"] / one["wall_s"]  # cores one worker keeps busy
        allowed = max(1.0, (os.cpu_count() or 1) / used) if used > 0 else 2.0
        allowed = min(2.0, allowed)
        got = one["wall_s"] / two["wall_s"]
        target = 1 + 0.8 * (allowed - 1)
        print(
            f"scaling 1 -> 2 workers: {got:.2f}x; one worker keeps {used:.2f} cores busy, so the idle cores "
            f"allow {allowed:.2f}x; target >= 80 % of that gain ({target:.2f}x): "
            f"{'PASS' if got >= target else 'FAIL'}"
        )


if __name__ == "__main__":
    main()
