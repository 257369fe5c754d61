"""ARS end to end on fixture episodes with ``sim_oracle`` (a scripted TEST DOUBLE, not a VLM): the real
agent loop and harness, every workflow, outcome conditioning, references, candidate auditing, the
curate stage through Hydra, and media retention."""

import json

import numpy as np
import pandas as pd
import pytest
from factories import curate_on_fixture, datasets_override

from ars.agent.media_retention import MediaSlot, retain
from ars.data.lerobot_io import DatasetSpec, LeRobotEpisodes, OutcomeSpec
from ars.scorers import ScorerParamsError, make_scorer
from ars.scoring import stage_curate

ORACLE = {"name": "sim_oracle"}


@pytest.fixture(scope="module")
def episodes(tiny_data):
    part = LeRobotEpisodes(
        DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]), "observation.images.main", OutcomeSpec()
    )
    return [part.open(i) for i in range(3)]


@pytest.mark.parametrize(
    "workflow", ["full", "single_context", "no_verification", "no_inspection_no_verification"]
)
def test_every_workflow_completes_through_the_harness(episodes, workflow):
    scorer = make_scorer("ars", vlm=ORACLE, workflow=workflow)
    s = scorer.score(episodes[0])
    assert s.status == "ok", s.error
    assert s.scale == 1000 and s.frames == list(range(30)) and s.points[-1] == 1000
    assert s.progress == [p / 1000 for p in s.points]
    tools = [t["tool"] for t in s.trace]
    assert tools[-1] == "complete_stage" and ("confirm_observations" in tools) == (
        workflow in ("full", "single_context")
    )
    assert ("inspect_visual" in tools) == (workflow != "no_inspection_no_verification")
    agents = set(s.usage)
    assert agents == ({"subagent", "primary"} if workflow == "full" else {"primary"})
    assert s.provenance["vlm"]["model"].startswith("sim_oracle (scripted test double")
    assert all(e["confirmed"] for e in s.events) or workflow not in ("full", "single_context")
    json.dumps(s.to_dict())  # the whole score (trace included) is JSON: no image bytes


def test_outcome_conditioning_and_failed_rollouts(episodes):
    scorer = make_scorer("ars", vlm=ORACLE, use_outcome=True)
    fail = scorer.score(episodes[1])  # a failed rollout: terminal must stay below 1000
    assert fail.status == "ok" and fail.points[-1] < 1000
    assert scorer.provenance()["use_outcome"] is True


def test_references_and_candidate_audit(episodes, tmp_path):
    from PIL import Image

    Image.fromarray(np.full((8, 8, 3), 200, np.uint8)).save(tmp_path / "done.png")
    (tmp_path / "refs.yaml").write_text(
        "references:\n"
        "  - {kind: text, text: 'cube on the disc', label: positive, progress: 1.0}\n"
        "  - {kind: image, path: done.png, label: positive}\n"
    )
    ref = make_scorer("ars", vlm=ORACLE, references=str(tmp_path / "refs.yaml"))
    s = ref.score(episodes[0])
    assert s.status == "ok" and ref.provenance()["references"]
    audit = make_scorer("ars", vlm=ORACLE, candidate_scorer="privileged")
    a = audit.score(episodes[0])
    assert a.status == "ok" and a.extra["edits"][0]["kind"] == "candidate"
    with pytest.raises(ScorerParamsError, match="media file .* not found"):
        (tmp_path / "bad.yaml").write_text("references:\n  - {kind: image, path: nope.png}\n")
        make_scorer("ars", vlm=ORACLE, references=str(tmp_path / "bad.yaml"))


def test_missing_vlm_is_a_clear_error():
    with pytest.raises(ScorerParamsError, match="vlm=sim_oracle"):
        make_scorer("ars")
    with pytest.raises(ScorerParamsError, match="known workflows"):
        make_scorer("ars", vlm=ORACLE, workflow="solo")


def test_retention_keeps_the_newest_media_as_images():
    img = {"type": "image_url", "image_url": {"url": "data:image/png;base64,AAAA"}}
    msgs = [{"role": "tool", "content": [{"type": "text", "text": f"ev{i}"}, img]} for i in range(4)]
    slots = [MediaSlot(i, f"ev{i}", (i, i + 1), note="grasp" if i == 0 else "") for i in range(4)]
    out = retain(msgs, slots, keep=2)
    kinds = [[p["type"] for p in m["content"]] for m in out]
    assert kinds == [["text", "text"], ["text", "text"], ["text", "image_url"], ["text", "image_url"]]
    assert (
        "ev0 (frames [0, 1]) dropped" in out[0]["content"][1]["text"]
        and "your note: grasp" in out[0]["content"][1]["text"]
    )
    assert msgs[0]["content"][1] is img  # the history itself is untouched


@pytest.mark.slow
def test_curate_stage_runs_ars_with_the_oracle(tiny_data, tmp_path):
    cfg, result = curate_on_fixture(tiny_data, tmp_path, ["curation=ars_ref", "vlm=sim_oracle"])
    assert result["n_failed_episodes"] == 0
    table = pd.read_parquet(tmp_path / "run" / "curate" / "progress.parquet")
    assert "points" in table and table.points.max() == 1000
    assert result["ars_usage"]["completion_rate"] == 1.0 and "subagent" in result["ars_usage"]["agents"]
    assert "| subagent |" in result["markdown"]
    views = sorted(p.suffix for p in (tmp_path / "run" / "curate" / "episodes").iterdir())
    assert views.count(".png") == views.count(".rrd") >= 1
    again = stage_curate.run(cfg, tmp_path / "run")  # cached: no new runs
    assert again["retained_ratio"] == result["retained_ratio"]


@pytest.mark.slow
def test_score_cli_scores_and_dry_runs(tiny_data, tmp_path, capsys):
    from ars.score import main

    common = [
        "dataset=lerobot",
        datasets_override(tiny_data["demos"], tiny_data["rollouts"], names=("d", "r")),
        "curation.horizon=5",
        f"paths.data_dir={tmp_path}",
        "progress_bars=false",
    ]
    assert (
        main([*common, "curation=ars", "vlm=sim_oracle", "curation.rule=none", f"out={tmp_path / 's'}"]) == 0
    )
    assert "completion 3/3 (100.00%)" in capsys.readouterr().out
    assert (tmp_path / "s" / "curate" / "progress.parquet").is_file()
    assert main([*common, "curation=ars", "vlm=qwen36_27b_vllm", "dry_run=true"]) == 0  # no server needed
    out = capsys.readouterr().out
    assert "estimate: 3 episodes x 25 queries" in out
    assert main([*common, "curation=ars", "vlm=nope"]) == 2
    assert "vlm" in capsys.readouterr().err
    from ars.show_episode import main as show

    assert show([*common, "curation=ars", "vlm=sim_oracle", "episode=3", f"out={tmp_path / 'v'}"]) == 0
    assert (tmp_path / "v" / "ep00003.png").is_file() and (tmp_path / "v" / "ep00003.rrd").is_file()
    assert show([*common, "curation=ars", "vlm=sim_oracle", "episode=0"]) == 2  # a demo: not scored
    assert "not scored with these settings" in capsys.readouterr().err


def test_shipped_libero_hints_reach_the_agents():
    from ars.agent.session import open_session
    from ars.common.config import REPO_ROOT
    from ars.data.trajectory import Trajectory
    from ars.scorers.task_hints import load_hints

    hints = load_hints(REPO_ROOT / "configs" / "hints" / "libero_long.yaml")
    assert len(hints) == 4
    task = "put the white mug on the left plate and put the yellow and white mug on the right plate"
    frames = np.zeros((5, 8, 8, 3), np.uint8)
    s = open_session(Trajectory.from_frames(frames, task), hints=hints[task])
    assert "Task-specific hints:\n- Left and right are the robot's" in s.opening()["text"]
    assert "robot's left plate" in s.call("read_robot_instruction", {})["message"]


def test_candidate_curve_from_a_file(episodes, tmp_path):
    rows = [
        {"dataset": "r", "dataset_episode_index": 0, "frame_index": f, "progress": p}
        for f, p in ((0, 0.0), (15, 0.3), (29, 1.0))
    ]
    pd.DataFrame(rows).to_parquet(tmp_path / "cand.parquet")
    scorer = make_scorer("ars", vlm=ORACLE, candidate_file=str(tmp_path / "cand.parquet"))
    s = scorer.score(episodes[0])
    assert s.status == "ok" and s.extra["edits"][0]["kind"] == "candidate"
    assert scorer.provenance()["candidate"] == {"table": "per-episode candidate curves"}
    assert scorer.input_digest(episodes[0]) != scorer.input_digest(episodes[1]) == "none"
    with pytest.raises(
        RuntimeError, match="r episode 1: no candidate curve"
    ):  # batch runs record it as failed
        scorer.score(episodes[1])
    with pytest.raises(ScorerParamsError, match="not both"):
        make_scorer("ars", vlm=ORACLE, candidate_file="x", candidate_scorer="privileged")
