"""LIBERO evaluation: the pure plan and summary, and one real rollout of a tiny random ACT (a TEST
DOUBLE policy) through LeRobot's LIBERO env on task 0 of libero_10, resumed without rerunning."""

import json

import pytest

from sim_eval.libero.evaluate import Job, main, plan, summarize
from sim_eval.libero.suites import get_suite


def test_plan_covers_tasks_and_init_states():
    jobs = plan(10, None, 3, seed=1000)
    assert len(jobs) == 30 and jobs[4] == Job(1, 1, 2001)
    assert [j.task_id for j in plan(10, [3], 2, 0)] == [3, 3]
    with pytest.raises(ValueError, match=r"tasks \[10\] outside 0..9"):
        plan(10, [10], 1, 0)
    s = get_suite("libero_10")
    assert (s.max_steps, s.n_tasks, s.wait_steps, s.n_init_states) == (520, 10, 10, 50)
    with pytest.raises(ValueError, match="known suites: libero_10"):
        get_suite("libero_100")


def test_rollouts_run_in_blocks_of_consecutive_init_states_of_one_task():
    from sim_eval.libero.evaluate import block_size, consecutive

    jobs = [Job(0, i, i) for i in (0, 1, 2, 4)] + [Job(1, 5, 1005)]
    assert [[(j.task_id, j.index) for j in b] for b in consecutive(jobs, 2)] == [
        [(0, 0), (0, 1)],
        [(0, 2)],
        [(0, 4)],
        [(1, 5)],
    ]
    assert (
        block_size(4, 1) == 10
        and block_size(1000, 4) == 10
        and block_size(8, 2) == 4
        and block_size(1, 4) == 1
    )


def test_summary_is_per_task_then_mean():
    rs = [
        {"task_id": 0, "index": 0, "task": "a", "success": True},
        {"task_id": 0, "index": 1, "task": "a", "success": False},
        {"task_id": 1, "index": 0, "task": "b", "success": True},
    ]
    s = summarize(rs)
    assert s["task_success"] == {"a": 0.5, "b": 1.0} and s["mean_success"] == 0.75 and s["n_rollouts"] == 3


@pytest.mark.libero
def test_one_rollout_of_a_checkpoint_resumes_and_aggregates(tmp_path, capsys):
    from tiny_libero_policy import save_tiny_act

    from sim_eval.aggregate import main as aggregate

    pm = save_tiny_act(tmp_path / "ckpt" / "000002" / "pretrained_model")
    out = tmp_path / "results" / "tiny" / "seed_0"
    args = [
        f"checkpoint={pm}",
        f"out={out}",
        "tasks=0",
        "rollouts=1",
        "max_steps=12",
        "image_size=64",
        "videos=1",
    ]
    args += ["method=tiny", "train_seed=0"]
    assert main(args) == 0
    rollout = out / "step_2" / "rollouts" / "task00_ep000.json"
    r = json.loads(rollout.read_text())
    assert r["task"] == "put both the alphabet soup and the tomato sauce in the basket"
    assert r["success"] is False and 1 <= r["steps"] <= 12 and r["video"].endswith(".mp4")
    stamp = rollout.stat().st_mtime_ns
    (out / "step_2.json").unlink()  # as if interrupted before the checkpoint result was written
    assert main(args) == 0 and rollout.stat().st_mtime_ns == stamp  # finished rollouts are not rerun
    step = json.loads((out / "step_2.json").read_text())
    assert step["mean_success"] == 0.0 and step["method"] == "tiny" and step["step"] == 2
    other = save_tiny_act(tmp_path / "other" / "000002" / "pretrained_model")
    assert main([f"checkpoint={other}", *args[1:]]) == 2  # another run's checkpoint into the same folder
    assert "holds the result of another checkpoint" in capsys.readouterr().err
    assert aggregate([f"results={tmp_path / 'results'}"]) == 0
    assert json.loads((tmp_path / "results" / "summary.json").read_text())["tiny"]["n_seeds"] == 1


def test_sweep_finds_each_finished_checkpoint_once(tmp_path):
    from sim_eval.libero.sweep import pending

    def run(name, method, seed, steps):
        r = tmp_path / "runs" / name
        (r / ".hydra").mkdir(parents=True)
        (r / ".hydra" / "config.yaml").write_text(f"seed: {seed}\ncuration:\n  name: {method}\n")
        for s in steps:
            pm = r / "train" / "checkpoints" / f"{s:06d}" / "pretrained_model"
            pm.mkdir(parents=True)
            (pm / "config.json").write_text("{}")
        return r

    run("0", "ars", 0, [2000, 3000, 4000])
    run("1", "ars", 1, [2000])
    (tmp_path / "runs" / "0" / "train" / "checkpoints" / "006000.partial").mkdir()  # being written
    results = tmp_path / "results"
    found = pending(tmp_path / "runs", results, every=2000)
    assert [(p.method, p.seed, p.step) for p in found] == [
        ("ars", 0, 2000),
        ("ars", 0, 4000),
        ("ars", 1, 2000),
    ]
    done = found[0].out(results) / "step_2000.json"
    done.parent.mkdir(parents=True)
    done.write_text("{}")
    assert [(p.seed, p.step) for p in pending(tmp_path / "runs", results, 2000)] == [(0, 4000), (1, 2000)]


@pytest.mark.libero
def test_collect_records_a_lerobot_dataset_with_sim_state_and_resumes(tmp_path, capsys):
    import numpy as np
    import pandas as pd
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from tiny_libero_policy import save_tiny_act

    from sim_eval.datagen.libero_collect import SIM_STATE_DIM
    from sim_eval.datagen.libero_collect import main as collect

    pm = save_tiny_act(tmp_path / "ckpt" / "pretrained_model")
    args = [
        f"checkpoint={pm}",
        f"out={tmp_path / 'c'}",
        "tasks=0",
        "rollouts=1",
        "max_steps=8",
        "image_size=64",
    ]
    assert collect(args) == 0
    cache = tmp_path / "c" / "cache" / "task00_ep000.npz"
    stamp = cache.stat().st_mtime_ns
    assert collect(args) == 0 and cache.stat().st_mtime_ns == stamp  # resumed from the cache
    root = tmp_path / "c" / "dataset"
    ds = LeRobotDataset("ars_learn/libero_rollouts", root=root, video_backend="pyav")
    assert ds.num_episodes == 1 and ds.num_frames == 9  # 8 actions + the final frame
    frame = ds[0]
    assert frame["observation.images.image"].shape == (3, 64, 64) and frame["observation.state"].shape == (8,)
    dim = int(frame["privileged.sim_state_dim"].reshape(-1)[0])
    assert 0 < dim <= SIM_STATE_DIM and np.any(frame["privileged.sim_state"][:dim].numpy() != 0)
    table = pd.read_parquet(root / "ars_episodes.parquet")
    assert table.outcome.tolist() == ["failure"] and table.task_id.tolist() == [0]
    from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec

    traj = LeRobotEpisodes(DatasetSpec("lib", "ars_learn/libero_rollouts", root), CAMERA, OutcomeSpec()).open(
        0
    )
    assert traj.n_frames == 9 and traj.outcome is False and traj.frames(0, 2).shape == (3, 64, 64, 3)
    assert traj.instruction == "put both the alphabet soup and the tomato sauce in the basket"
    goals = traj.feature("privileged.goals").reshape(9, -1, 18)
    assert goals[0, :, 0].tolist() == [1, 1, 0, 0]  # two placement goals (soup, sauce), two unused blocks
    from ars.scorers import make_scorer

    score = make_scorer("privileged").score(traj)  # curation=privileged scores it without a simulator
    assert len(score.progress) == 9 and all(0.0 <= p < 0.98 for p in score.progress)


CAMERA = "observation.images.image"


def test_missing_libero_and_bad_tasks_are_named(tmp_path, monkeypatch, capsys):
    from tiny_libero_policy import save_tiny_act

    from sim_eval.libero import runtime

    pm = save_tiny_act(tmp_path / "pretrained_model")
    assert main([f"checkpoint={pm}", f"out={tmp_path}", "tasks=0,x"]) == 2
    assert "tasks='0,x'" in capsys.readouterr().err

    def missing():
        raise runtime.LiberoUnavailable("LIBERO is not installed; run `make setup`")

    monkeypatch.setattr("sim_eval.libero.evaluate.prepare", missing)
    assert main([f"checkpoint={pm}", f"out={tmp_path}"]) == 2
    assert "run `make setup`" in capsys.readouterr().err


def _libero_env(task_id: int):
    from sim_eval.libero.runtime import prepare

    prepare()
    from lerobot.envs.libero import LiberoEnv
    from libero.libero import benchmark

    suite = benchmark.get_benchmark_dict()["libero_10"]()
    env = LiberoEnv(
        suite,
        task_id,
        "libero_10",
        obs_type="pixels_agent_pos",
        observation_width=32,
        observation_height=32,
        episode_index=0,
    )
    env.reset(seed=0)
    return env


@pytest.mark.libero
def test_goal_probe_geometry_agrees_with_libero_predicates():
    """Task 9 (mug into the microwave, close it): teleporting the mug into the heating region and closing
    the door satisfy both predicates, and the recorded geometry says so too."""
    import numpy as np

    from ars.scorers.goal_progress import GOAL_WIDTH, goals_progress
    from sim_eval.libero.goal_probe import GoalProbe

    env = _libero_env(9)
    try:
        inner = env._env.env
        probe = GoalProbe(inner)
        assert probe.goals == [
            ["in", "white_yellow_mug_1", "microwave_1_heating_region"],
            ["close", "microwave_1"],
        ]
        start = probe.measure().reshape(-1, GOAL_WIDTH)
        assert start[0, :2].tolist() == [1, 0] and start[1, :2].tolist() == [2, 0]  # placement, articulation
        assert start[1, 2] < start[1, 3]  # the door starts open, below its closed range
        mug = inner.get_object("white_yellow_mug_1").joints[0]
        centre = np.array(inner.sim.data.get_site_xpos("microwave_1_heating_region"))
        inner.sim.data.set_joint_qpos(mug, np.concatenate([centre, [1, 0, 0, 0]]))
        inner.sim.data.set_joint_qpos("microwave_1_microjoint", 0.0)
        inner.sim.forward()
        end = probe.measure().reshape(-1, GOAL_WIDTH)
        assert end[:2, 1].tolist() == [1, 1]  # both predicates now hold
        local, lo, hi = end[0, 8:11], end[0, 11:14], end[0, 14:17]
        assert np.all(lo <= local) and np.all(local <= hi)  # the mug is inside the recorded box
        assert end[1, 3] <= end[1, 2] <= end[1, 4]  # the joint is inside its target range
        rows = np.stack([start.reshape(-1), end.reshape(-1)])
        np.testing.assert_allclose(goals_progress(rows, np.zeros(2, bool))[1], 1.0)
        state = np.asarray(env._env.get_sim_state())
        np.testing.assert_allclose(probe.replay(state[None])[0], end.reshape(-1), atol=1e-5)
    finally:
        env.close()


def test_libero_stage_picks_multiples_of_every_and_the_last_checkpoint():
    from sim_eval.run_files import checkpoint_steps

    assert checkpoint_steps([1000, 2000, 3000, 4000, 5000], 2000, "all") == [2000, 4000, 5000]
    assert checkpoint_steps([2000, 4000], 2000, "all") == [2000, 4000]
    assert checkpoint_steps([1000, 2000, 3000], 2000, "last") == [3000]
    assert checkpoint_steps([], 2000, "all") == []


@pytest.mark.libero
def test_evaluate_stage_runs_libero_on_every_checkpoint_into_the_sweep_layout(tmp_path):
    """train.py's evaluate stage with eval.kind=libero (what each job of the Hydra multirun does)."""
    from factories import compose_config
    from tiny_libero_policy import save_tiny_act

    from ars.common import atomic
    from sim_eval import stage_evaluate
    from sim_eval.aggregate import collect, summarize

    run = tmp_path / "run"
    for step in (2, 3):
        save_tiny_act(run / "train" / "checkpoints" / f"{step:06d}" / "pretrained_model")
    atomic.write_json(run / "curate" / "summary.json", {"retained_ratio": 0.25})
    results = tmp_path / "results"
    cfg = compose_config(
        [
            "curation=privileged",
            "seed=1",
            f"run_dir={run}",
            "progress_bars=false",
            "eval.kind=libero",
            "eval.libero.tasks=0",
            "eval.libero.rollouts=1",
            "eval.libero.max_steps=6",
            "eval.libero.image_size=64",
            "eval.libero.videos=0",
            "eval.libero.every=2",
            f"eval.libero.results={results}",
        ]
    )
    summary = stage_evaluate.run(cfg, run)
    assert [c["step"] for c in summary["checkpoints"]] == [2, 3]  # the multiple of 2, and the last
    assert summary["best"]["step"] == 2  # all 0.0: ties go to the earliest step
    step3 = json.loads((results / "privileged" / "seed_1" / "step_3.json").read_text())
    assert step3["retained"] == 0.25 and step3["method"] == "privileged" and step3["seed"] == 1
    assert (run / "evaluate" / "success.png").stat().st_size > 0
    assert summarize(collect(results))["privileged"]["final_mean"] == 0.0


@pytest.mark.libero
def test_sweep_cli_evaluates_a_new_checkpoint_once_with_the_runs_retained_ratio(tmp_path, capsys):
    from tiny_libero_policy import save_tiny_act

    from ars.common import atomic
    from sim_eval.libero.sweep import main as sweep

    run = tmp_path / "runs" / "0"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "config.yaml").write_text("seed: 2\ncuration:\n  name: ars\n")
    atomic.write_json(run / "curate" / "summary.json", {"retained_ratio": 0.5})
    save_tiny_act(run / "train" / "checkpoints" / "000004" / "pretrained_model")
    results = tmp_path / "results"
    args = [f"runs={tmp_path / 'runs'}", f"results={results}", "every=2", "tasks=0", "rollouts=1"]
    args += ["max_steps=4", "image_size=64", "videos=0"]
    assert sweep(args) == 0
    step = json.loads((results / "ars" / "seed_2" / "step_4.json").read_text())
    assert (step["retained"], step["seed"], step["step"]) == (0.5, 2, 4)
    stamp = (results / "ars" / "seed_2" / "step_4.json").stat().st_mtime_ns
    assert sweep(args) == 0 and "done: 0 checkpoint(s)" in capsys.readouterr().out
    assert (results / "ars" / "seed_2" / "step_4.json").stat().st_mtime_ns == stamp
