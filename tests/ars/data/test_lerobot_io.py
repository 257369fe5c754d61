"""Episodes of LeRobot datasets as Trajectories: frames on demand, labels, sources, and bad inputs."""

import numpy as np
import pandas as pd
import pytest
from factories import TASK_A, TASK_B, frame_value, make_dataset

from ars.common.atomic import write_parquet
from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, LeRobotEpisodes, OutcomeSpec
from ars.data.trajectory import TrajectoryError

CAM = "observation.images.main"


def catalog(tiny_data, outcome=None):
    return EpisodeCatalog(
        [
            DatasetSpec("demos", "test/demos", tiny_data["demos"], "demo"),
            DatasetSpec("rollouts", "test/rollouts", tiny_data["rollouts"], "rollout"),
        ],
        CAM,
        outcome or OutcomeSpec(),
    )


def test_global_indices_follow_config_order(tiny_data):
    keys = catalog(tiny_data).keys()
    assert [(k.dataset, k.local_index, k.index) for k in keys] == [
        ("demos", 0, 0),
        ("demos", 1, 1),
        ("rollouts", 0, 2),
        ("rollouts", 1, 3),
        ("rollouts", 2, 4),
    ]


def test_trajectory_fields(tiny_data):
    cat = catalog(tiny_data)
    t = cat.open(cat.keys()[3])
    assert (t.n_frames, t.last_frame, t.fps, t.size) == (26, 25, 10.0, (32, 32))
    assert t.instruction == "pick up the blue sphere and place it on the target"
    assert t.source == "rollout" and t.outcome is False
    assert cat.open(cat.keys()[2]).outcome is True


def test_frames_decode_any_range_in_original_indices(tiny_data):
    cat = catalog(tiny_data)
    t = cat.open(cat.keys()[2])
    frames = t.frames(5, 11, step=3)  # original frames 5, 8, 11
    assert frames.shape == (3, 32, 32, 3) and frames.dtype == np.uint8
    red = frames[..., 0].reshape(3, -1).mean(axis=1)
    assert np.allclose(red, [frame_value(i) for i in (5, 8, 11)], atol=6)
    again = t.frames_at(np.array([11, 5, 11]))
    assert np.allclose(
        again[..., 0].reshape(3, -1).mean(axis=1), [frame_value(i) for i in (11, 5, 11)], atol=6
    )


def test_frame_range_outside_episode_is_refused(tiny_data):
    cat = catalog(tiny_data)
    t = cat.open(cat.keys()[0])
    with pytest.raises(TrajectoryError, match=r"demos episode 0: frame range \[20, 30\]"):
        t.frames(20, 30)


def test_features_are_per_frame_arrays(tiny_data):
    cat = catalog(tiny_data)
    t = cat.open(cat.keys()[2])
    assert t.feature("privileged.object_pos").shape == (30, 3)
    with pytest.raises(TrajectoryError, match="no per-frame feature 'nope'"):
        t.feature("nope")
    second = cat.open(cat.keys()[3])  # rows 30..55 of the rollouts dataset: its own rows, in order
    state = second.feature("observation.state")
    assert state.dtype == np.float64 and np.array_equal(state, np.repeat(np.arange(26.0)[:, None], 9, 1))
    assert second.feature("next.success").shape == (26, 1)


def test_outcome_from_episode_table_and_source_column(tiny_data, rollouts_copy):
    table = pd.DataFrame(
        {
            "episode_index": [0, 1, 2],
            "outcome": ["failure", "success", "failure"],
            "source": ["demo", "rollout", "rollout"],
        }
    )
    write_parquet(rollouts_copy / "ars_episodes.parquet", table)
    part = LeRobotEpisodes(
        DatasetSpec("r", "test/rollouts", rollouts_copy, "table"), CAM, OutcomeSpec(kind="table")
    )
    assert [part.open(i).outcome for i in range(3)] == [False, True, False]
    assert [part.open(i).source for i in range(3)] == ["demo", "rollout", "rollout"]


def test_no_outcome(tiny_data):
    cat = catalog(tiny_data, OutcomeSpec(kind="none"))
    assert cat.open(cat.keys()[2]).outcome is None


def test_missing_dataset_names_the_fix(tmp_path):
    with pytest.raises(TrajectoryError, match="no LeRobot dataset at .*make demo"):
        LeRobotEpisodes(DatasetSpec("x", "a/b", tmp_path / "absent"), CAM, OutcomeSpec())


def test_old_format_points_to_lerobot_converter(rollouts_copy):
    info = rollouts_copy / "meta" / "info.json"
    info.write_text(info.read_text().replace('"v3.0"', '"v2.1"'))
    with pytest.raises(TrajectoryError, match="convert_dataset_v21_to_v30"):
        LeRobotEpisodes(DatasetSpec("x", "test/rollouts", rollouts_copy), CAM, OutcomeSpec())


def test_unknown_camera_lists_the_cameras(tiny_data):
    with pytest.raises(
        TrajectoryError, match=r"camera 'observation.images.wrist'.*available: \['observation"
    ):
        LeRobotEpisodes(
            DatasetSpec("x", "test/rollouts", tiny_data["rollouts"]),
            "observation.images.wrist",
            OutcomeSpec(),
        )


def test_missing_outcome_feature_is_named(tiny_data):
    with pytest.raises(TrajectoryError, match="outcome feature 'done'"):
        LeRobotEpisodes(
            DatasetSpec("x", "test/rollouts", tiny_data["rollouts"]), CAM, OutcomeSpec(feature="done")
        )


def _episodes_meta(root):
    return next((root / "meta" / "episodes").rglob("*.parquet"))


def test_missing_video_names_the_episode(rollouts_copy):
    for f in (rollouts_copy / "videos").rglob("*.mp4"):
        f.unlink()
    with pytest.raises(TrajectoryError, match="r episode 0: video file .* is missing"):
        LeRobotEpisodes(DatasetSpec("r", "test/rollouts", rollouts_copy), CAM, OutcomeSpec())


def test_corrupt_video_names_the_episode(rollouts_copy):
    for f in (rollouts_copy / "videos").rglob("*.mp4"):
        f.write_bytes(b"this is not a video" * 50)
    part = LeRobotEpisodes(DatasetSpec("r", "test/rollouts", rollouts_copy), CAM, OutcomeSpec())
    with pytest.raises(TrajectoryError, match="r episode 0: video file .* corrupt or unreadable"):
        part.open(0)


def test_mismatched_frame_counts_name_the_episode(rollouts_copy):
    path = _episodes_meta(rollouts_copy)
    df = pd.read_parquet(path)
    df.loc[1, f"videos/{CAM}/to_timestamp"] += 0.5
    df.to_parquet(path)
    part = LeRobotEpisodes(DatasetSpec("r", "test/rollouts", rollouts_copy), CAM, OutcomeSpec())
    part.open(0)
    with pytest.raises(
        TrajectoryError, match="r episode 1: the observation.images.main video spans 31 frames"
    ):
        part.open(1)


def test_empty_instruction_names_the_episode(rollouts_copy):
    path = _episodes_meta(rollouts_copy)
    df = pd.read_parquet(path)
    df["tasks"] = [["  "]] * len(df)
    df.to_parquet(path)
    part = LeRobotEpisodes(DatasetSpec("r", "test/rollouts", rollouts_copy), CAM, OutcomeSpec())
    with pytest.raises(TrajectoryError, match="r episode 0: the instruction .* is empty"):
        part.open(0)


def test_duplicate_dataset_names_refused(tiny_data):
    spec = DatasetSpec("same", "test/demos", tiny_data["demos"])
    with pytest.raises(TrajectoryError, match="unique"):
        EpisodeCatalog([spec, spec], CAM, OutcomeSpec())


def test_shared_outcome_table_with_dataset_column(tiny_data, tmp_path):
    table = tmp_path / "labels.csv"
    pd.DataFrame(
        {
            "dataset": ["demos", "rollouts", "rollouts", "rollouts"],
            "episode_index": [0, 0, 1, 2],
            "outcome": ["success", "failure", "success", "failure"],
        }
    ).to_csv(table, index=False)
    cat = catalog(tiny_data, OutcomeSpec(kind="table", table=str(table)))
    assert [cat.open(k).outcome for k in cat.keys()] == [True, None, False, True, False]


def test_shared_table_without_dataset_column_is_refused(tiny_data, tmp_path):
    table = tmp_path / "labels.csv"
    pd.DataFrame({"episode_index": [0, 0], "outcome": ["success", "failure"]}).to_csv(table, index=False)
    part = LeRobotEpisodes(
        DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]),
        CAM,
        OutcomeSpec(kind="table", table=str(table)),
    )
    with pytest.raises(TrajectoryError, match="needs a 'dataset' column"):
        part.open(0)


def test_demo_dataset_without_labels_is_fine(tiny_data):
    cat = catalog(tiny_data, OutcomeSpec(kind="table", table="absent.parquet"))
    assert cat.open(cat.keys()[0]).outcome is None
    with pytest.raises(TrajectoryError, match="absent.parquet does not exist"):
        cat.open(cat.keys()[2])


def test_fingerprint_changes_with_the_recorded_data(tiny_data, tmp_path):
    same_shape = make_dataset(
        tmp_path / "other",
        [dict(n=30, task=TASK_A, success=False), dict(n=26, task=TASK_B), dict(n=4, task=TASK_A)],
        repo_id="test/rollouts",
    )
    a = LeRobotEpisodes(DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]), CAM, OutcomeSpec())
    b = LeRobotEpisodes(DatasetSpec("r", "test/rollouts", same_shape), CAM, OutcomeSpec())
    assert a.open(0).fingerprint != b.open(0).fingerprint
    assert a.open(0).fingerprint == a.open(0).fingerprint
