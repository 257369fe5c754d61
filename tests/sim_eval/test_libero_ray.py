"""LIBERO sweeps on Ray (``executor=ray``): a local Ray with 2 CPU actors evaluates the checkpoints of a
tiny random ACT (a TEST DOUBLE policy) through LeRobot's LIBERO env, one actor SIGKILLed mid-block, a
checkpoint written after the watcher started, and a checkpoint that cannot be loaded; the sweep itself
interrupted mid-way and restarted first."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from ray_procs import actor_pids

from sim_eval.libero.evaluate import Job
from sim_eval.libero.ray_eval import blocks_of

REPO = Path(__file__).resolve().parents[2]


def test_blocks_are_consecutive_rollouts_of_one_task():
    jobs = [Job(0, i, i) for i in range(5)] + [Job(1, 0, 1000), Job(1, 2, 1002)]
    blocks = blocks_of("k", ("ckpt", "libero_10", 64, 4, 0, "w"), jobs, size=2)
    assert [[(j.task_id, j.index) for j in b.jobs] for b in blocks] == [
        [(0, 0), (0, 1)],
        [(0, 2), (0, 3)],
        [(0, 4)],
        [(1, 0)],
        [(1, 2)],
    ]
    assert blocks[0].label() == "checkpoint ckpt, task 0, rollouts 0..1"
    with pytest.raises(ValueError, match="block=0"):
        blocks_of("k", (), jobs, size=0)


def test_ray_settings_without_executor_ray_are_refused(tmp_path, capsys):
    from sim_eval.libero.sweep import main as sweep

    args = [f"runs={tmp_path}", f"results={tmp_path / 'r'}", "ray.eval.actors=2"]
    assert sweep(args) == 2
    assert "ray settings need executor=ray" in capsys.readouterr().err


@pytest.mark.ray
def test_an_unreachable_ray_address_is_named_at_once(tmp_path, capsys, monkeypatch):
    import socket

    import ray

    from sim_eval.libero.sweep import main as sweep

    def no_init(*args, **kwargs):  # Ray's own connection attempt would retry for minutes
        raise AssertionError("ray.init was called for an address that takes no connection")

    monkeypatch.setattr(ray, "init", no_init)

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    args = [f"runs={tmp_path}", f"results={tmp_path / 'r'}", "executor=ray", f"ray.address=127.0.0.1:{port}"]
    assert sweep(args) == 2
    err = capsys.readouterr().err
    assert (
        f"cannot reach the Ray cluster at ray.address='127.0.0.1:{port}'" in err and "ray start --head" in err
    )


def _files(root: Path) -> dict[str, int]:
    return {str(p.relative_to(root)): p.stat().st_mtime_ns for p in root.rglob("rollouts/*.json")}


ROLLOUT = "libero.rollout_written"  # the hold point after a rollout's result file is written


@pytest.mark.libero
@pytest.mark.ray
@pytest.mark.slow
def test_watch_on_ray_survives_a_killed_actor_picks_up_new_checkpoints_and_names_a_bad_one(tmp_path):
    """Every actor holds after each rollout it writes while the hold is armed, so the interrupt and the kill
    land mid-way by construction, whatever the machine's speed."""
    from process_sync import Holds, wait_for
    from tiny_libero_policy import save_tiny_act

    runs, results = tmp_path / "runs", tmp_path / "results"
    run = runs / "0"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "config.yaml").write_text("seed: 1\ncuration:\n  name: ars\n")
    ckpts = run / "train" / "checkpoints"
    save_tiny_act(ckpts / "000002" / "pretrained_model")
    bad = runs / "1"
    (bad / ".hydra").mkdir(parents=True)
    (bad / ".hydra" / "config.yaml").write_text("seed: 1\ncuration:\n  name: vanilla\n")
    broken = save_tiny_act(bad / "train" / "checkpoints" / "000002" / "pretrained_model")
    (broken / "model.safetensors").write_bytes(b"not a safetensors file")

    cmd = [sys.executable, "-m", "sim_eval.libero.sweep", f"runs={runs}", f"results={results}"]
    cmd += ["every=2", "tasks=0", "rollouts=4", "block=2", "max_steps=4", "image_size=64", "videos=0"]
    cmd += ["poll_s=1", "executor=ray", "ray.local_cpus=2", "ray.eval.actors=2", "ray.eval.num_cpus=0.5"]
    holds = Holds(tmp_path / "holds")
    env = {**os.environ, **holds.env, "PYTHONPATH": f"{REPO}{os.pathsep}{REPO / 'tests' / 'sim_eval'}"}
    first = results / "ars" / "seed_1" / "step_2"

    # a sweep interrupted mid-way (Ctrl-C) while its actors are held after their first rollout ...
    holds.arm(ROLLOUT)
    log = tmp_path / "sweep1.log"
    with log.open("w") as out:
        proc = subprocess.Popen(cmd, cwd=REPO, stdout=out, stderr=subprocess.STDOUT, env=env)
    try:
        wait_for("an actor held after its first rollout", lambda: holds.reached(ROLLOUT), proc, log)
    finally:
        proc.send_signal(signal.SIGINT)
        code = proc.wait(
            timeout=600
        )  # a bound for a hung sweep only: Ray's shutdown is slow on a busy machine
    assert code == 130, log.read_text()[-4000:]
    assert "interrupted: finished rollouts" in log.read_text()
    interrupted = _files(first)
    assert 0 < len(interrupted) <= 2, "each of the 2 actors holds after its first rollout"

    # ... is restarted as a watcher: an actor held after a new rollout (mid-block) is SIGKILLed, then the
    # hold is released; a checkpoint appears later
    holds.forget(ROLLOUT)
    log = tmp_path / "sweep.log"
    with log.open("w") as out:
        proc = subprocess.Popen(cmd + ["watch=true"], cwd=REPO, stdout=out, stderr=subprocess.STDOUT, env=env)
    try:
        held = wait_for("a held rollout of the restart", lambda: holds.reached(ROLLOUT), proc, log)
        before = _files(first)
        assert len(before) > len(interrupted), "the restart wrote a new rollout before holding"
        victim = held[0]["pid"]
        assert victim in actor_pids("EvalActor"), "the held process is a Ray evaluation actor"
        os.kill(victim, signal.SIGKILL)
        holds.release(ROLLOUT)
        # a checkpoint written after the watcher started, and the end of training
        save_tiny_act(ckpts / "000004" / "pretrained_model")
        (run / "train" / "summary.json").write_text("{}")
        wait_for("the aggregate", (results / "summary.json").is_file, proc, log)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
    text = log.read_text()
    after = _files(results)
    assert all(after[f"ars/seed_1/step_2/{k}"] == v for k, v in before.items()), (
        "a finished rollout ran again"
    )
    for step in (2, 4):
        r = json.loads((results / "ars" / "seed_1" / f"step_{step}.json").read_text())
        assert (r["n_rollouts"], r["step"], r["seed"]) == (4, step, 1)
        assert len(list((results / "ars" / "seed_1" / f"step_{step}" / "rollouts").glob("*.json"))) == 4
    # the checkpoint that cannot be loaded is named with the worker, and gets no result file
    assert f"cannot load {broken}" in text and "(worker " in text, text[-3000:]
    assert not (results / "vanilla" / "seed_1" / "step_2.json").exists()
    summary = json.loads((results / "summary.json").read_text())
    assert "ars" in summary and "vanilla" not in summary
