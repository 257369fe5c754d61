"""The README's "Use it on your own data" sequence, run in the order written, on a dataset this project did
not make (written with LeRobot's own API: two non-square cameras, 15 fps, 7-D state and action, a task per
episode, no success feature), with the loopback server (a TEST DOUBLE of a VLM: scripted answers, not a
model) standing in for the served model and tiny step counts.

What needs a GPU is checked without running it: the ``vllm serve`` line must be the one ``ars.preflight``
documents, and each ``train.py`` command is composed and validated exactly as written (π0.5, 200,000
steps) before it runs with ``policy=act`` and a few steps. The chain then shows: ARS scored the rollouts,
the ACT checkpoint loads with LeRobot's ``ACTPolicy.from_pretrained``, LeRobot's ``RABCWeights`` reads the
RA-BC export, the sessions and the plan are in the store, the trials are logged at the prompt, and the
summary compares the two configurations."""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from ars_player import ars_reply
from foreign_dataset import CAMERAS, HEIGHT, WIDTH, make_foreign_dataset
from loopback_server import ScriptedOpenAIServer, completion
from rr_helpers import REPO, cli_env
from test_doc_sequence import drive_prompt, expand, logical_lines

README = REPO / "README.md"
MARKER = "<!-- own-data sequence:"
QWEN = "Qwen/Qwen3.6-27B"
GPU_URL = "http://gpu01:8000/v1"
# what the test adds to each train.py command, and only that: a CPU policy, a few steps, few trials
TINY = [
    "policy=act",
    "train.steps=4",
    "train.save_every=4",
    "train.batch_size=4",
    "eval.real_robot.trials=3",
    "progress_bars=false",
    "curation.concurrency=3",
]

pytestmark = pytest.mark.slow


def own_data_block() -> str:
    text = README.read_text()
    heading = text.index("\n## Use it on your own data\n")
    marker = text.index(MARKER, heading)
    assert marker < text.index("\n## ", heading + 1), "the marker left the section"
    m = re.compile(r"```bash\n(.*?)```", re.S).search(text, marker)
    assert m, "no ```bash block after the marker"
    return m.group(1)


def _preflight_replies() -> list:
    """What a healthy Qwen server answers to the preflight's four probes (scripted: a TEST DOUBLE)."""
    return [
        completion(tool_calls=[("record_number", {"n": 7})]),
        completion("Red."),
        completion("42", reasoning="17 + 25 = 42"),
        completion("42"),
    ]


def _served_line() -> list[str]:
    """The ``vllm serve`` command ars/preflight.py documents for configs/vlm/qwen36_27b_vllm.yaml."""
    import ars.preflight

    doc = re.sub(r"\\\n\s*", " ", ars.preflight.__doc__ or "")
    line = next(x for x in doc.splitlines() if x.strip().startswith("vllm serve"))
    return shlex.split(line)


def _compose(args: list[str]):
    from hydra import compose, initialize_config_dir

    from ars.common.config import register

    register()
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base="1.3"):
        return compose(config_name="config", overrides=["run_dir=/tmp/unused", *args])


def _env() -> dict[str, str]:
    return {**cli_env(), "HYDRA_FULL_ERROR": "0", "OMP_NUM_THREADS": "1"}


def test_the_readme_own_data_sequence_runs_in_the_order_written(tmp_path):
    from sim_eval.pipeline import validate

    lab = tmp_path / "lab"
    variables = {
        # episodes longer than the real-robot horizon H = 50 (4-4.3 s at 15 fps)
        "DEMOS": str(make_foreign_dataset(lab / "demos", "demos", 2, "demo", seed=1, frames=(60, 64))),
        "ROLLOUTS": str(
            make_foreign_dataset(lab / "rollouts", "rollouts", 3, "rollout", seed=2, frames=(60, 64))
        ),
        "DB": str(tmp_path / "cell1.db"),
    }
    ran: list[str] = []
    runs: list[Path] = []
    outputs: list[str] = []
    with ScriptedOpenAIServer(models=[QWEN], default=ars_reply) as server:
        server.script(_preflight_replies())
        for line in logical_lines(own_data_block()):
            tokens = shlex.split(line, comments=True)
            if len(tokens) == 1 and re.fullmatch(r"[A-Z_][A-Z0-9_]*=\S*", tokens[0]):
                name = tokens[0].split("=", 1)[0]
                assert name in variables, f"the test does not know the README's {name}="
                continue
            args = [expand(t, variables).replace(GPU_URL, server.url) for t in tokens]
            if args[:2] == ["vllm", "serve"]:  # a GPU server: checked against the documented line, not run
                assert args == _served_line(), "the README's vllm line differs from ars/preflight.py's"
                ran.append("vllm serve (checked)")
                continue
            if args[:3] == ["python", "-m", "ars.preflight"]:
                r = subprocess.run(
                    [sys.executable, *args[1:]], cwd=tmp_path, env=_env(), capture_output=True, text=True
                )
                assert r.returncode == 0 and "verdict: READY" in r.stdout, r.stdout + r.stderr
            elif args[:2] == ["python", "train.py"]:
                as_written = _compose(args[2:])
                validate(as_written)  # the GPU command itself is valid as written
                assert (as_written.policy.name, as_written.train.steps) == ("pi05", 200000)
                run = tmp_path / f"run{len(runs)}"
                r = subprocess.run(
                    [sys.executable, str(REPO / "train.py"), *args[2:], *TINY]
                    + [f"paths.data_dir={tmp_path / 'data'}", f"hydra.run.dir={run}"],
                    cwd=tmp_path,
                    env=_env(),
                    capture_output=True,
                    text=True,
                    timeout=900,
                )
                assert r.returncode == 0, f"{line}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
                runs.append(run)
                outputs.append(r.stdout)
            elif args[:3] == ["python", "-m", "real_robot"] and args[3:5] == ["session", "resume"]:
                outputs.append(drive_prompt(args[3:], tmp_path))
            elif args[:3] == ["python", "-m", "real_robot"]:
                r = subprocess.run(
                    [sys.executable, *args[1:]], cwd=tmp_path, env=_env(), capture_output=True, text=True
                )
                assert r.returncode == 0, r.stderr
                outputs.append(r.stdout)
            else:
                pytest.fail(f"the README's sequence holds a command the test does not run: {line}")
            ran.append(" ".join(args[:4]))
    assert len(ran) == len([x for x in logical_lines(own_data_block()) if "=" not in x.split()[0]])
    assert len(runs) == 2

    baseline, ars = runs
    # the baseline started no scorer; ARS (against the test double) scored every rollout
    assert json.loads((baseline / "curate" / "summary.json").read_text())["scorer"]["scorer"] == "none"
    scores = [json.loads(x) for x in (ars / "curate" / "scores.jsonl").read_text().splitlines()]
    assert sorted((s["dataset"], s["status"]) for s in scores) == [("rollouts", "ok")] * 3
    report = json.loads((ars / "report.json").read_text())
    assert report["config"]["dataset"]["camera"] == CAMERAS[0]
    assert report["config"]["curation"]["scorer"]["params"]["references"] == "from_demos"
    assert any(b.get("model") == QWEN for b in server.chat_bodies)  # the run talked to the "server"

    from lerobot.policies.act.modeling_act import ACTPolicy

    policy = ACTPolicy.from_pretrained(ars / "train" / "checkpoints" / "000004" / "pretrained_model")
    shapes = {k: tuple(v.shape) for k, v in policy.config.input_features.items()}
    assert shapes == {
        CAMERAS[0]: (3, HEIGHT, WIDTH),
        CAMERAS[1]: (3, HEIGHT, WIDTH),
        "observation.state": (7,),
    }

    from lerobot.rewards.sarm.rabc import RABCWeights

    rabc = ars / "curate" / "lerobot_weights" / "rollouts_sarm_progress.parquet"
    RABCWeights(progress_path=rabc, chunk_size=50, head_mode="sparse", kappa=1e-6)

    plan = json.loads((ars / "evaluate" / "real_robot.json").read_text())
    assert (plan["session"], plan["baseline_session"], plan["plan"]) == (
        "ars_ref",
        "bc_demo",
        "ars_ref_vs_bc_demo",
    )
    assert f"next:   {plan['next']}" in outputs[1]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert sorted(k for k in summary if not k.startswith("_")) == ["ars_ref", "bc_demo"]
    assert summary["ars_ref"]["n"] == summary["bc_demo"]["n"] == 3
    assert 0 <= summary["ars_ref"]["pairwise"]["bc_demo"] <= 1
    assert not os.environ.get("ARS_VLM_API_KEY") or "ARS_VLM_API_KEY" not in outputs[1]
