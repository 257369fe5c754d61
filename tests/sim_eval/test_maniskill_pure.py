"""Simulator-free logic of the ManiSkill demo data: configs, predicates, control math, fault plans, CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim_eval.datagen.cli_args import ArgError, parse_args
from sim_eval.maniskill import ee_control, success
from sim_eval.maniskill.episode_config import (
    MIN_GOAL_TRAVEL,
    MIN_OBJECT_GAP,
    PLACEMENT_X,
    PLACEMENT_Y,
    sample_episode_config,
)
from sim_eval.maniskill.faults import (
    FAULT_TYPES,
    GIVE_UP_STAGES,
    FaultPlan,
    rollout_plan,
    sample_fault_plan,
)
from sim_eval.maniskill.features import lerobot_features
from sim_eval.maniskill.objects import COLOURS, SHAPES
from sim_eval.maniskill.plan import Idle, Stop, expert_plan, segment_labels


def test_episode_config_is_a_function_of_the_seed() -> None:
    assert sample_episode_config(7) == sample_episode_config(7)
    assert sample_episode_config(7) != sample_episode_config(8)


@pytest.mark.parametrize("seed", range(40))
def test_episode_config_respects_layout_rules(seed: int) -> None:
    cfg = sample_episode_config(seed)
    target, other, goal = map(np.asarray, (cfg.target_xy, cfg.other_xy, cfg.goal_xy))
    for xy in (target, other, goal):
        assert PLACEMENT_X[0] <= xy[0] <= PLACEMENT_X[1] and PLACEMENT_Y[0] <= xy[1] <= PLACEMENT_Y[1]
    assert np.linalg.norm(target - other) >= MIN_OBJECT_GAP
    assert np.linalg.norm(goal - target) >= MIN_GOAL_TRAVEL
    assert cfg.target_name != cfg.other_name  # the instruction picks out one object
    assert cfg.target_shape in SHAPES and cfg.other_colour in COLOURS
    assert cfg.instruction == f"pick up the {cfg.target_colour} {cfg.target_shape} and place it on the target"


def test_success_predicates_on_arrays() -> None:
    goal = np.array([0.0, 0.0, 0.0])
    pos = np.array([[0.01, 0.0, 0.02], [0.05, 0.0, 0.02], [0.0, 0.0, 0.06], [0.0, 0.0, 0.02]])
    speed = np.array([0.0, 0.0, 0.0, 0.5])
    placed = success.placed(pos, goal, 0.04, 0.02, speed)
    assert placed.tolist() == [True, False, False, False]  # inside; outside radius; lifted; moving
    assert success.succeeded(placed, np.array([False, False, False, False])).tolist() == placed.tolist()
    assert not success.succeeded(placed, np.array([True, False, False, False]))[0]  # still held


def test_grasp_yaw_picks_the_nearest_equivalent_heading() -> None:
    # An oblong box at yaw 0: fingers (TCP y) must close along its x axis -> TCP yaw = pi/2 or -pi/2.
    assert ee_control.grasp_yaw(0.0, np.pi, 1.4) == pytest.approx(np.pi / 2)
    assert ee_control.grasp_yaw(0.0, np.pi, -1.4) == pytest.approx(-np.pi / 2)
    assert ee_control.grasp_yaw(0.3, 0.0, 0.7) == 0.7  # round: keep the current yaw


def test_pose_action_points_toward_the_target_and_saturates() -> None:
    quat = ee_control.down_rotation(0.0).as_quat(scalar_first=True)
    a = ee_control.pose_action(np.zeros(3), quat, np.array([1.0, 0.0, 0.0]), 0.0, ee_control.GRIPPER_CLOSED)
    assert a.shape == (7,) and a.dtype == np.float32
    assert a[0] > 0 and abs(a[1]) < 1e-6 and abs(a[2]) < 1e-6  # moves along +x only
    assert np.linalg.norm(a[:3]) * ee_control.POS_SCALE <= 0.06 + 1e-6  # capped per step
    assert np.allclose(a[3:6], 0.0, atol=1e-6) and a[6] == ee_control.GRIPPER_CLOSED
    turned = ee_control.pose_action(np.zeros(3), quat, np.zeros(3), 0.5, 1.0)
    assert np.sign(turned[5]) == np.sign(ee_control.ROT_SIGN)  # yaw command sign matches the controller
    assert np.linalg.norm(turned[3:6]) <= 1.0 + 1e-6


def test_expert_plan_has_the_pick_and_place_phases_in_order() -> None:
    labels = segment_labels(expert_plan())
    order = ["approach", "descend", "close", "lift", "transport", "lower", "release", "retreat"]
    assert [label for label in labels if label in order] == order


def test_fault_plans_are_seeded_and_never_clean() -> None:
    plans = [sample_fault_plan(np.random.default_rng(i)) for i in range(300)]
    assert plans[:5] == [sample_fault_plan(np.random.default_rng(i)) for i in range(5)]
    assert all(p.names for p in plans)  # every rollout carries at least one fault
    seen = {name for p in plans for name in p.names}
    assert seen == set(FAULT_TYPES)
    outcomes = {p.outcome for p in plans}
    assert outcomes == {"clean", "drop", "misplace", "give_up"}


def test_rollout_plan_segments_follow_the_fault_plan() -> None:
    cfg = sample_episode_config(3)
    labels = segment_labels(rollout_plan(cfg, FaultPlan(push_other=True, outcome="clean")))
    assert labels[:4] == ["push_approach", "push_descend", "push", "push_lift"] and "release" in labels
    drop = segment_labels(rollout_plan(cfg, FaultPlan(outcome="drop", recover=True)))
    assert drop.index("drop") < drop.index("regrasp_close") < drop.index("replace_release")
    for stage in GIVE_UP_STAGES:
        plan = rollout_plan(cfg, FaultPlan(outcome="give_up", give_up_stage=stage))
        assert isinstance(plan[-1], Stop) and "release" not in segment_labels(plan)
    idle = rollout_plan(cfg, FaultPlan(idle_steps=9, idle_at=0.5))
    assert [s.steps for s in idle if isinstance(s, Idle) and s.label == "idle"] == [9]
    names = FaultPlan(missed_grasp="high", outcome="misplace", recover=True).names
    assert names == ("missed_grasp", "misplace", "recovery")
    with pytest.raises(ValueError, match="outcome"):
        FaultPlan(outcome="explode")


def test_features_contract_names_and_shapes() -> None:
    feats = lerobot_features(96)
    assert feats["observation.images.main"] == {
        "dtype": "video",
        "shape": (96, 96, 3),
        "names": ["height", "width", "channels"],
    }
    assert feats["observation.state"]["shape"] == (9,) and feats["action"]["shape"] == (7,)
    assert feats["next.success"]["dtype"] == "bool"
    privileged = {k: v["shape"] for k, v in feats.items() if k.startswith("privileged.")}
    assert privileged == {
        "privileged.tcp_pos": (3,),
        "privileged.object_pos": (3,),
        "privileged.object_quat": (4,),
        "privileged.other_pos": (3,),
        "privileged.other_quat": (4,),
        "privileged.goal_pos": (3,),
        "privileged.goal_radius": (1,),
        "privileged.object_rest_z": (1,),
        "privileged.is_grasped": (1,),
        "privileged.is_placed": (1,),
    }
    assert all(
        v["dtype"] == "float32"
        for k, v in feats.items()
        if k.startswith(("privileged.", "obs", "act")) and v["dtype"] != "video"
    )


def test_cli_parses_key_values() -> None:
    args = parse_args(["out=/tmp/x", "demos=3", "rollouts=5", "seed=2", "image_size=64"])
    assert (args.out, args.demos, args.rollouts, args.seed, args.image_size) == (Path("/tmp/x"), 3, 5, 2, 64)
    assert parse_args(["out=d"]).demos == 20


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["out=d", "colour=red"], "colour"),
        (["out=d", "demos=many"], "demos"),
        (["out=d", "image_size=63"], "image_size"),
        (["out=d", "rollouts=0"], "rollouts"),
        (["demos=2"], "out"),
        (["out=d", "seed"], "seed"),
    ],
)
def test_cli_errors_name_the_key(argv: list[str], named: str) -> None:
    with pytest.raises(ArgError, match=named) as err:
        parse_args(argv)
    assert "\n" not in str(err.value)


def test_cli_main_exits_with_a_one_line_error(capsys: pytest.CaptureFixture[str]) -> None:
    from sim_eval.datagen.demo_data import main

    assert main(["out=somewhere", "bogus=1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "bogus" in err and "\n" not in err


def test_generator_names_its_cache_and_datasets() -> None:
    from sim_eval.datagen.demo_data import cache_path, dataset_paths

    out = Path("/x")
    assert dataset_paths(out) == {"demo": out / "maniskill_demos", "rollout": out / "maniskill_rollouts"}
    assert cache_path(out, "rollout", 3) == out / ".episodes" / "rollout_3.npz"


def test_episode_seeds_depend_on_seed_source_and_index() -> None:
    from sim_eval.maniskill.rollout import episode_seed

    seeds = {episode_seed(s, src, i) for s in (0, 1) for src in ("demo", "rollout") for i in range(20)}
    assert len(seeds) == 80 and episode_seed(0, "demo", 3) == episode_seed(0, "demo", 3)
    with pytest.raises(ValueError, match="source"):
        episode_seed(0, "teleop", 0)


def test_finished_episodes_read_per_episode_files_and_old_journals(tmp_path: Path) -> None:
    import json

    from sim_eval.maniskill.checkpoint_eval import collect_episodes, episode_path, finished_episodes
    from sim_eval.maniskill.ray_eval import blocks_of

    folder = tmp_path / "000002_abc"
    ep = {"seed": 9, "success": True, "steps": 3, "video": None}
    journal = folder.with_name("000002_abc.jsonl")  # what earlier versions appended, a torn last line
    journal.write_text(json.dumps({**ep, "state": 0}) + "\n" + '{"state": 1, "se')
    folder.mkdir()
    episode_path(folder, 2).write_text(json.dumps({**ep, "state": 2}))
    assert sorted(finished_episodes(folder)) == [0, 2]
    assert [e["state"] for e in collect_episodes(folder, [(2, 9), (0, 9)])] == [2, 0]
    with pytest.raises(KeyError, match="no result for state 1"):
        collect_episodes(folder, [(0, 9), (1, 9)])

    states = [(i, 100 + i) for i in range(7)]
    fields = dict(pretrained="p", folder="f", image_size=64, state_key="s", env_state_keys=(), max_steps=4)
    blocks = blocks_of("step 2", states, 3, videos=((0, "v0.mp4"), (4, "v4.mp4")), **fields)
    assert [b.states for b in blocks] == [tuple(states[0:3]), tuple(states[3:6]), tuple(states[6:])]
    assert [b.videos for b in blocks] == [((0, "v0.mp4"),), ((4, "v4.mp4"),), ()]
    with pytest.raises(ValueError, match="block=0"):
        blocks_of("step 2", states, 0, **fields)
