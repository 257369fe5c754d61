"""Training the progress model from a teacher (``python -m ars.distill``, issue 28 part 2) on a tiny LeRobot
dataset whose frames show a bar as long as the label: held-out episodes are tracked (per-episode correlation
>= 0.9), a resumed run ends bit for bit where an uninterrupted one does, the teacher must match the
dataset, the labelled draw is seeded, and bad inputs are one ``error:`` line with exit status 2."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from ars.common import atomic
from ars.curation.review_store import Decision
from ars.distill.__main__ import main
from ars.distill.modeling_progress import ProgressRewardModel
from ars.distill.subset import choose_labelled, parse_labelled, split_held_out
from ars.distill.teacher import TeacherCurves, apply_review, check_alignment
from ars.distill.train import TrainSettings
from ars.distill.training_errors import LabelledError, TeacherMismatch, TrainSettingsError

CAMERA = "observation.images.front"
PX, FPS, N_EPISODES = 32, 10, 12
TASKS = ("stack the cups", "wipe the table")
TINY = [
    "image_size=16", "frame_stack=2", "ensemble=3", "channels=4,8", "width=16", "hidden=32",
    "batch=32", "lr=0.003", "eval_every=50", "checkpoint_every=100", "shift=0",
]  # fmt: skip
STEPS = 400


def label_curve(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(native frames, progress there): every second frame and the last; a rise with a plateau and, for
    some episodes, a setback, so progress is not a function of the frame index."""
    native = np.unique(np.r_[np.arange(0, n, 2), n - 1])
    steps = rng.uniform(0.0, 1.0, native.size - 1) * (rng.uniform(size=native.size - 1) > 0.25)
    p = np.r_[0.0, np.cumsum(steps)]
    p = p / p[-1] * rng.uniform(0.6, 1.0)
    if rng.uniform() < 0.3:
        k = int(native.size * 0.7)
        p[k:] = np.maximum(p[k:] - 0.3, 0.05)
    return native, np.round(p, 4)


def bar_frame(progress: float) -> np.ndarray:
    """A grey frame with a white bar whose length is ``progress`` of the width."""
    img = np.full((PX, PX, 3), 40, np.uint8)
    img[8:24, : int(round(progress * PX))] = 230
    return img


@pytest.fixture(scope="module")
def bars(tmp_path_factory) -> dict:
    """The dataset (12 episodes of 18-22 frames, two tasks, noise state) and its teacher table."""
    import datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    os.environ.setdefault("SVT_LOG", "1")
    datasets.disable_progress_bars()
    tmp = tmp_path_factory.mktemp("bars")
    root = tmp / "bars"
    features = {
        CAMERA: {"dtype": "video", "shape": (PX, PX, 3), "names": ["height", "width", "channels"]},
        "observation.state": {"dtype": "float32", "shape": (3,), "names": None},
        "action": {"dtype": "float32", "shape": (2,), "names": None},
        "privileged.tcp_pos": {"dtype": "float32", "shape": (3,), "names": None},
    }
    ds = LeRobotDataset.create("lab/bars", FPS, features, root=root, use_videos=True, video_backend="pyav")
    rng = np.random.default_rng(7)
    rows, lengths = [], {}
    for ep in range(N_EPISODES):
        n = int(rng.integers(18, 23))
        native, values = label_curve(rng, n)
        dense = np.interp(np.arange(n), native, values)
        for i in range(n):
            ds.add_frame(
                {
                    CAMERA: bar_frame(dense[i]),
                    "observation.state": rng.standard_normal(3).astype(np.float32),
                    "action": np.zeros(2, np.float32),
                    "privileged.tcp_pos": np.zeros(3, np.float32),
                    "task": TASKS[ep % 2],
                }
            )
        ds.save_episode(parallel_encoding=False)
        rows.append(pd.DataFrame({"episode_index": ep, "frame_index": native, "progress": values}))
        lengths[ep] = n
    ds.finalize()
    table = pd.concat(rows, ignore_index=True)
    atomic.write_parquet(tmp / "teacher.parquet", table)
    return {"root": root, "table": tmp / "teacher.parquet", "rows": table, "lengths": lengths, "tmp": tmp}


@pytest.fixture(autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # bit-exact comparisons need the same kernels' blocking on every run
    yield
    torch.set_num_threads(threads)


def distill(bars: dict, out: Path, *extra: str, teacher: Path | None = None) -> int:
    return main(
        [f"teacher={teacher or bars['table']}", f"dataset={bars['root']}", f"out={out}", *TINY, *extra]
    )


@pytest.fixture(scope="module")
def trained(bars) -> Path:
    """One uninterrupted run of STEPS steps on every episode."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    out = bars["tmp"] / "full"
    assert distill(bars, out, f"steps={STEPS}") == 0
    torch.set_num_threads(threads)
    return out


def test_training_tracks_the_teacher_on_held_out_episodes(trained):
    summary = json.loads((trained / "summary.json").read_text())
    eps = summary["episodes"]
    assert (eps["labelled"], eps["train"], eps["held_out"]) == (12, 10, 2)
    assert not set(eps["train_episodes"]) & set(eps["held_out_episodes"])
    held = summary["held_out"]
    print("held-out correlation", held["correlation"], "MAE", held["mae"], "coverage", held["calibration"])
    assert held["correlation_median"] >= 0.9, held
    assert 0.0 <= held["calibration"]["coverage"] <= 1.0 and held["mae"] < 0.15
    rows = [json.loads(line) for line in (trained / "loss.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows] == list(range(50, STEPS + 1, 50))
    assert rows[-1]["train_loss"] < rows[0]["train_loss"]
    assert summary["best_step"] in [r["step"] for r in rows]
    assert (trained / "loss.png").stat().st_size > 0
    model = ProgressRewardModel.from_pretrained(trained / "model")
    assert model.config.camera_keys == [CAMERA] and model.config.tasks == sorted(TASKS)
    cal = held["calibration"]  # the spread is scaled on the held-out episodes, and saved with the model
    assert cal["uncertainty_scale"] > 0 and float(model.uncertainty_scale) == pytest.approx(
        cal["uncertainty_scale"]
    )


def test_the_uncertainty_scale_puts_the_teacher_inside_the_interval_at_80_percent():
    from ars.distill.held_out import Z80, held_out_figures, uncertainty_scale

    rng = np.random.default_rng(0)
    targets = {e: rng.uniform(0, 1, 50) for e in range(4)}
    sigma = {e: np.full(50, 0.01) for e in range(4)}  # overconfident: errors are ~0.1
    preds = {e: (targets[e] + 0.1 * rng.standard_normal(50), sigma[e]) for e in range(4)}
    native = {e: np.arange(50) for e in range(4)}
    c = uncertainty_scale(preds, targets, native)
    assert c > 5 and held_out_figures(preds, targets, native)["coverage_80"] < 0.2
    scaled = {e: (p, s * c) for e, (p, s) in preds.items()}
    assert held_out_figures(scaled, targets, native)["coverage_80"] == pytest.approx(0.8, abs=0.01)
    assert Z80 == pytest.approx(1.2816, abs=1e-4)


def test_resume_ends_bit_for_bit_where_an_uninterrupted_run_does(bars, trained):
    out = bars["tmp"] / "resumed"
    assert distill(bars, out, "steps=200") == 0  # stopped at a checkpoint, as an interruption leaves it
    assert json.loads((out / "summary.json").read_text())["steps"] == 200
    assert distill(bars, out, f"steps={STEPS}", "resume=true") == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed_from"] == 200 and summary["steps"] == STEPS
    assert (out / "loss.jsonl").read_text() == (trained / "loss.jsonl").read_text()
    assert (out / "model" / "model.safetensors").read_bytes() == (
        trained / "model" / "model.safetensors"
    ).read_bytes()
    last = [torch.load(d / "checkpoint" / "state.pt", weights_only=False)["model"] for d in (out, trained)]
    assert all(torch.equal(last[0][k], last[1][k]) for k in last[0])


def test_a_teacher_that_does_not_match_the_dataset_names_the_episodes(bars, tmp_path, capsys):
    rows = bars["rows"]
    rows = rows[rows.episode_index != 5].copy()
    t3 = bars["lengths"][3]
    rows = pd.concat([rows, pd.DataFrame({"episode_index": [3], "frame_index": [t3], "progress": [1.0]})])
    atomic.write_parquet(tmp_path / "bad.parquet", rows)
    assert distill(bars, tmp_path / "out", teacher=tmp_path / "bad.parquet") == 2
    err = capsys.readouterr().err
    assert "episode(s) 5 of the dataset have no teacher curve" in err, err
    assert f"3 (scored to frame {t3}, last frame {t3 - 1})" in err, err
    assert not (tmp_path / "out").exists()
    atomic.write_parquet(tmp_path / "fp.parquet", bars["rows"], {"data_fingerprint": "0123456789abcdef"})
    assert distill(bars, tmp_path / "out", teacher=tmp_path / "fp.parquet") == 2
    assert "scored on other recorded data" in capsys.readouterr().err


def test_check_alignment_lists_every_kind_of_difference():
    with pytest.raises(TeacherMismatch) as e:
        check_alignment({0: 9, 1: 5, 7: 3}, {0: 10, 1: 10, 2: 10})
    msg = str(e.value)
    assert "7 are not in the dataset" in msg and "2 of the dataset" in msg and "1 (scored to frame 5" in msg
    check_alignment({0: 9}, {0: 10, 1: 10}, required=[0])  # an explicit labelled list needs only its own


def test_the_labelled_draw_is_seeded():
    eps = list(range(40))
    a, b = choose_labelled(eps, 0.5, seed=3), choose_labelled(eps, 0.5, seed=3)
    assert a == b and len(a) == 20 and a == sorted(a)
    assert choose_labelled(eps, 0.5, seed=4) != a
    assert split_held_out(a, 3) == split_held_out(a, 3) and len(split_held_out(a, 3)[1]) == 4
    assert (
        parse_labelled("0,3,7") == (0, 3, 7) and parse_labelled("3,") == (3,) and parse_labelled("1") == 1.0
    )
    assert choose_labelled(eps, (7, 3), seed=0) == [3, 7]
    tasks = {e: "rare" if e < 4 else "common" for e in eps}  # 4 rare, 36 common: 1 and 9 of 10 at 25 %
    strat = choose_labelled(eps, 0.25, seed=3, tasks=tasks)
    assert len(strat) == 10 and sum(e < 4 for e in strat) == 1
    assert choose_labelled(eps, 0.25, seed=3, tasks=tasks) == strat
    for bad in ("0", "1.5", "-0.2", "a,b"):
        with pytest.raises(LabelledError):
            parse_labelled(bad)
    with pytest.raises(TrainSettingsError, match="not a multiple of eval_every"):
        TrainSettings(eval_every=50, checkpoint_every=75)


def test_review_corrections_replace_the_teachers_curve():
    from ars.data.trajectory import EpisodeKey

    keys = {0: EpisodeKey("d", 0, 0), 1: EpisodeKey("d", 1, 1), 2: EpisodeKey("d", 2, 2)}
    curves = TeacherCurves(
        {e: np.linspace(0, 1, 5) for e in keys}, {e: np.array([0, 2, 4]) for e in keys}, keys
    )

    def decision(local: int, kind: str, fp: str = "fp", segments=None) -> Decision:
        return Decision(local, "d", local, fp, kind, "", segments, "ann", "now")

    fix = [{"start": 0, "end": 4, "start_value": 0, "end_value": 400}]
    decisions = {("d", 0): decision(0, "correct", segments=fix), ("d", 1): decision(1, "exclude"),
                 ("d", 2): decision(2, "exclude", fp="old")}  # fmt: skip
    reviewed, info = apply_review(curves, decisions, lambda ep: "fp")
    np.testing.assert_allclose(reviewed.progress[0], [0, 0.1, 0.2, 0.3, 0.4])
    assert list(reviewed.native[0]) == [0, 1, 2, 3, 4]
    assert reviewed.episodes == [0, 2] and (info["correct"], info["exclude"], info["stale"]) == (1, 1, 1)


@pytest.mark.parametrize(
    "args, expected",
    [
        (["labelled=1.5"], "outside (0, 1]"),
        (["labelled=0"], "outside (0, 1]"),
        (["labelled=0,99"], "episode(s) [99] that the teacher/dataset does not have"),
        ([f"camera={CAMERA},observation.images.nope"], f"its cameras are: {CAMERA}"),
        (["camera=privileged.tcp_pos"], "simulator-only"),
        (["state=privileged.tcp_pos"], "simulator-only"),
        (["state=observation.velocity"], "no state feature 'observation.velocity'"),
        (["labelled=0,"], "at least 2"),
        (["stpes=3"], "unknown key 'stpes'"),
        (["patience=-1"], "patience=-1 >= 0"),
    ],
)
def test_bad_inputs_are_one_error_line_and_status_2(bars, tmp_path, capsys, args, expected):
    assert distill(bars, tmp_path / "out", "steps=5", *args) == 2
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("error:")]
    assert len(lines) == 1 and expected in lines[0] and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


def test_an_out_folder_of_another_run_is_refused(bars, trained, capsys):
    before = (trained / "model" / "model.safetensors").read_bytes()
    assert distill(bars, trained, f"steps={STEPS}", "seed=1", "resume=true") == 2
    assert "holds a different distillation run (seed differ)" in capsys.readouterr().err
    assert distill(bars, trained, f"steps={STEPS}") == 2
    assert "pass resume=true" in capsys.readouterr().err
    assert main([f"teacher={bars['table']}", f"out={trained}"]) == 2
    assert "name the LeRobot dataset it scored with dataset=" in capsys.readouterr().err
    assert (trained / "model" / "model.safetensors").read_bytes() == before


def test_a_scored_run_with_a_review_store_is_a_teacher(bars, tmp_path):
    """A run directory (``curate/progress.parquet`` + the dataset entries of ``report.json``) teaches, and a
    reviewer's correction is in force for the episode it names."""
    from ars.curation.review_store import NewDecision, ReviewStore, dataset_identity
    from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec

    run = tmp_path / "run"
    rows = bars["rows"].assign(dataset="bars", dataset_episode_index=bars["rows"].episode_index)
    atomic.write_parquet(run / "curate" / "progress.parquet", rows)
    entry = {"name": "bars", "repo_id": "lab/bars", "root": str(bars["root"]), "source": "rollout"}
    config = {"dataset": {"name": "lab", "camera": CAMERA, "datasets": [entry]}}
    atomic.write_json(run / "report.json", {"run_dir": str(run), "stages": {}, "config": config})
    catalog = EpisodeCatalog([DatasetSpec("bars", "lab/bars", bars["root"])], CAMERA, OutcomeSpec("none"))
    fingerprint = catalog.part(catalog.keys()[1]).episode_fingerprint(1)
    store = ReviewStore(tmp_path / "review.sqlite", dataset_identity("lab", ["bars"]))
    last = bars["lengths"][1] - 1
    segment = {"start": 0, "end": last, "start_value": 0, "end_value": 500}
    store.add(NewDecision("bars", 1, fingerprint, "correct", "ann", segments=[segment]))
    out = tmp_path / "out"
    args = [f"teacher={run}", f"out={out}", f"review={tmp_path / 'review.sqlite'}", "labelled=0,1,2,3"]
    assert main([*args, *TINY, "steps=4"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["episodes"]["labelled_episodes"] == [0, 1, 2, 3] and summary["cameras"] == [CAMERA]
    assert summary["review"]["correct"] == 1 and summary["review"]["corrected"] == [1]


def test_random_shifts_move_a_whole_stack_alike_and_are_drawn_from_seed_and_step():
    from ars.distill.batches import shift_stacks

    base = torch.randint(0, 200, (2, 1, 3, 8, 8), generator=torch.Generator().manual_seed(0))
    frames = (base + torch.arange(3).reshape(1, 3, 1, 1, 1)).to(torch.uint8)  # frame t = frame 0 + t
    a = shift_stacks(frames, step=5, seed=1, pad=2)
    assert torch.equal(a, shift_stacks(frames, step=5, seed=1, pad=2)) and a.shape == frames.shape
    assert a.dtype == torch.uint8
    for t in range(3):  # one offset for every frame of an item's stack: time differences survive
        assert torch.equal(a[:, t].int() - a[:, 0].int(), torch.full_like(a[:, 0].int(), t))
    moved = [not torch.equal(shift_stacks(frames, step, 1, pad=2), frames) for step in range(10)]
    assert any(moved)
    assert torch.equal(shift_stacks(frames, 5, 1, pad=0), frames)
