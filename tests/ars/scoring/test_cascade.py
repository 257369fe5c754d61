"""``curation=distilled`` and ``curation=cascade`` (issue 28, part 3) on the tiny fixture datasets.

The progress model here is tiny and randomly initialised (seeded): these tests check the plumbing (the
scorer's curves are the model's, the cascade's routing, counts, review queue and bad inputs), not how well
a trained model tracks a teacher (tests/ars/distill/test_distill_train.py does). The teacher is the
privileged scorer, which reads the fixture's simulator-state features.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from factories import CAMERA, TASK_A, curate_on_fixture, save_tiny_model

from ars.common.config import ConfigError
from ars.curation.cascade_route import CascadeSettingsError, Routing, route
from ars.distill.errors import MissingCamera, NotAProgressModel, UnseenTask
from ars.distill.modeling_progress import ProgressRewardModel

# -- routing, against uncertainties computed by hand ------------------------------------------------------


def test_the_least_sure_go_to_the_teacher_up_to_the_cap_and_labelled_ones_always_do():
    u = {10: 0.10, 11: 0.50, 12: 0.30, 13: 0.50, 14: 0.05, 15: 0.20}
    r = route(u, labelled={11, 99}, teacher_share=0.34, threshold=None, n_scored=6)
    # cap = floor(0.34 * 6) = 2; 11 is labelled; of the rest 13 (0.50) then 12 (0.30); 99 is not scored
    assert r == Routing(labelled=(11,), routed=(13, 12), model=(10, 14, 15), cap=2)
    assert r.teacher == (11, 12, 13)


def test_a_threshold_routes_only_episodes_above_it_and_ties_go_by_episode_index():
    u = {0: 0.4, 1: 0.4, 2: 0.1, 3: 0.4}
    assert route(u, (), 1.0, threshold=0.4, n_scored=4).routed == ()  # strictly above
    assert route(u, (), 1.0, threshold=0.3, n_scored=4).routed == (0, 1, 3)
    assert route(u, (), 0.5, threshold=0.3, n_scored=4).routed == (0, 1)  # cap 2, ties by index
    assert route(u, (), 0.1, threshold=None, n_scored=4).routed == ()  # floor(0.4) = 0


def test_the_benchmark_shares_send_thirty_percent_to_the_teacher():
    rng = np.random.default_rng(0)
    u = dict(enumerate(rng.uniform(0, 0.3, 300)))
    labelled = set(rng.choice(300, 60, replace=False).tolist())
    r = route(u, labelled, 0.1, None, 300)
    assert len(r.labelled) == 60 and len(r.routed) == 30 and len(r.teacher) == 90
    others = sorted((v, e) for e, v in u.items() if e not in labelled)
    assert min(u[e] for e in r.routed) >= max(v for v, e in others if e not in r.routed)


@pytest.mark.parametrize("share, threshold", [(0.0, None), (1.5, None), (-0.1, None), (0.1, -1.0)])
def test_shares_and_thresholds_out_of_range_are_named(share, threshold):
    with pytest.raises(CascadeSettingsError, match="curation.cascade"):
        route({0: 0.1}, (), share, threshold, 1)


# -- the curate stage --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def distill_run(tmp_path_factory, tiny_data) -> Path:
    """A distillation run's folder (``model/`` + the ``summary.json`` that lists its labelled episodes:
    rollout 0, global index 2) holding the tiny random model."""
    out = tmp_path_factory.mktemp("distilled")
    save_tiny_model(out / "model")
    labelled = {str(Path(tiny_data["rollouts"]).resolve()): [0]}
    (out / "summary.json").write_text(json.dumps({"episodes": {"labelled_by_dataset": labelled}}))
    return out


def direct_scores(model_dir: Path, tiny_data, episode: int):
    """What the model says of a rollout of the fixture, computed here without the scorer."""
    from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec
    from ars.distill.episodes import resize_frames

    model = ProgressRewardModel.from_pretrained(model_dir)
    cat = EpisodeCatalog(
        [DatasetSpec("r", "test/rollouts", Path(tiny_data["rollouts"]), "rollout")],
        CAMERA,
        OutcomeSpec("feature", "next.success", None, None),
    )
    t = cat.open(cat.keys()[episode])
    frames = resize_frames(t.frames(), 16)
    state = t.feature("observation.state")
    p, u = model.progress_and_uncertainty({CAMERA: frames}, state, t.instruction)
    return p.numpy(), u.numpy()


def curves(run: Path) -> dict[int, np.ndarray]:
    prog = pd.read_parquet(run / "curate" / "progress.parquet")
    return {
        int(e): g.sort_values("frame_index").progress.to_numpy() for e, g in prog.groupby("episode_index")
    }


def test_distilled_scores_every_rollout_with_the_models_curve_and_caches_it(tiny_data, tmp_path, distill_run):
    over = ["curation=distilled", f"curation.scorer.params.model={distill_run}"]
    _, result = curate_on_fixture(tiny_data, tmp_path, over)
    got = curves(tmp_path / "run")
    assert sorted(got) == [2, 3, 4]  # the rollouts (demos are not scored)
    for local, ep in enumerate((2, 3, 4)):
        p, _ = direct_scores(distill_run / "model", tiny_data, local)
        np.testing.assert_allclose(got[ep], p, atol=1e-6)
    assert result["scorer"]["scorer"] == "distilled" and "model_sha256" in result["scorer"]
    assert result["rule"] == "zero"
    # a second run reads the score cache: same curves
    _, again = curate_on_fixture(tiny_data, tmp_path, over)
    for ep, p in curves(tmp_path / "run").items():
        np.testing.assert_array_equal(p, got[ep])


def test_the_cascade_routes_labelled_and_least_sure_episodes_to_the_teacher(tiny_data, tmp_path, distill_run):
    from omegaconf import OmegaConf

    from ars.reports import run_report
    from ars.review.queue import ordered
    from ars.review.run_data import RunData

    uncertainty = {
        2 + i: float(direct_scores(distill_run / "model", tiny_data, i)[1].mean()) for i in range(3)
    }
    least_sure = max((3, 4), key=lambda e: (uncertainty[e], -e))  # 2 is labelled
    over = [
        "curation=cascade",
        f"curation.scorer.params.model={distill_run}",
        "curation.cascade.teacher.name=privileged",
        "curation.cascade.teacher_share=0.34",  # 3 rollouts: cap 1
    ]
    cfg, result = curate_on_fixture(tiny_data, tmp_path, over)
    run_report.write(tmp_path / "run", OmegaConf.to_container(cfg, resolve=True), {"curate": result})
    c = result["cascade"]
    assert c["episodes"] == {
        "scored": 3, "model": 1, "teacher": 2, "teacher_labelled": 1, "teacher_routed": 1,
        "teacher_failed_kept_model": 0, "model_failed": 0,
    }  # fmt: skip
    assert [r["episode_index"] for r in c["routed"]] == [least_sure]
    assert c["routed"][0]["uncertainty"] == pytest.approx(uncertainty[least_sure], abs=1e-5)
    assert c["teacher"]["scorer"] == "privileged" and c["not_spent"]["queries"] == 0.0  # no VLM usage
    got = curves(tmp_path / "run")
    _, privileged = curate_on_fixture(tiny_data, tmp_path / "p", ["curation=privileged"])
    teacher = curves(tmp_path / "p" / "run")
    for ep in (2, least_sure):
        np.testing.assert_array_equal(got[ep], teacher[ep])
    kept_model = ({3, 4} - {least_sure}).pop()
    np.testing.assert_allclose(
        got[kept_model], direct_scores(distill_run / "model", tiny_data, kept_model - 2)[0], atol=1e-6
    )
    lines = [json.loads(x) for x in (tmp_path / "run" / "curate" / "scores.jsonl").read_text().splitlines()]
    assert {x["episode_index"]: x["scorer"] for x in lines} == {
        2: "privileged",
        least_sure: "privileged",
        kept_model: "distilled",
    }
    queue = json.loads((tmp_path / "run" / "curate" / "review_queue.json").read_text())
    assert [e["episode_index"] for e in queue["episodes"]] == [least_sure]
    first, priority = ordered(RunData.load(tmp_path / "run").episodes.values())[0]
    assert first.index == least_sure and priority.label == "cascade"
    assert "Cascade: 1 episode(s) on the model's curve, 2 on the teacher's" in result["markdown"]


# -- bad input ---------------------------------------------------------------------------------------------


def test_a_folder_that_holds_no_model_is_named_with_how_to_train_one(tiny_data, tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(NotAProgressModel, match=r"curation.scorer.params.model.*python -m ars.distill"):
        curate_on_fixture(
            tiny_data, tmp_path, ["curation=distilled", f"curation.scorer.params.model={tmp_path / 'empty'}"]
        )


def test_no_model_given_is_a_config_error(tiny_data, tmp_path):
    with pytest.raises(ConfigError, match=r"model is not set.*curation.scorer.params.model"):
        curate_on_fixture(tiny_data, tmp_path, ["curation=distilled"])


def test_an_unseen_task_stops_before_any_episode_is_scored(tiny_data, tmp_path):
    save_tiny_model(tmp_path / "m", tasks=(TASK_A,))
    with pytest.raises(UnseenTask, match="is not one the progress model"):
        curate_on_fixture(
            tiny_data, tmp_path, ["curation=distilled", f"curation.scorer.params.model={tmp_path / 'm'}"]
        )
    assert not (tmp_path / "run" / "curate" / "progress.parquet").exists()


def test_a_model_of_another_camera_names_the_one_to_set(tiny_data, tmp_path):
    save_tiny_model(tmp_path / "m", camera="observation.images.wrist")
    with pytest.raises(MissingCamera, match="set dataset.camera=observation.images.wrist"):
        curate_on_fixture(
            tiny_data, tmp_path, ["curation=distilled", f"curation.scorer.params.model={tmp_path / 'm'}"]
        )


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["curation.cascade.teacher_share=0"], "teacher_share must be in \\(0, 1\\]"),
        (["curation.cascade.teacher_share=1.5"], "teacher_share must be in \\(0, 1\\]"),
        (
            ["curation.cascade.teacher.name=distilled"],
            "curation.cascade.teacher.name='distilled' is not valid",
        ),
        (["curation.scorer.name=privileged"], "needs curation.scorer.name=distilled"),
    ],
)
def test_bad_cascade_settings_are_config_errors(tiny_data, tmp_path, distill_run, overrides, message):
    base = [
        "curation=cascade",
        f"curation.scorer.params.model={distill_run}",
        "curation.cascade.teacher.name=privileged",
    ]
    with pytest.raises(ConfigError, match=message):
        curate_on_fixture(tiny_data, tmp_path, [*base, *overrides])
