"""Scoring ARS under an unreliable endpoint: the loopback server (a TEST DOUBLE playing the ARS tool workflow,
``tests/ars_player.py``; no model) injects 5xx, 429/503 with Retry-After, connection resets, replies past
the timeout, malformed tool arguments, unknown tools, text-only replies and agents that never finish.

Every episode ends scored or failed with a reason; a run SIGKILLed mid-way and restarted rescores nothing
finished, loses nothing, finishes the dead run's in-flight episodes concurrently and leaves no lease
behind; the API key appears in no output file.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from ars_player import FaultMix, ars_reply
from factories import TASK_A, TASK_B, make_dataset
from loopback_server import ScriptedOpenAIServer

from ars.common.config import REPO_ROOT

pytestmark = pytest.mark.slow
SECRET = "sk-loopback-SECRET-7f3a"
N_ROLLOUTS = 9
NEVER = 17  # episodes of this many frames never finish (the fault mix keeps them inspecting)


@pytest.fixture(scope="module")
def rollouts(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("fault_data")
    lengths = [20 + (i % 3) for i in range(N_ROLLOUTS - 1)] + [NEVER]
    eps = [dict(n=n, task=TASK_A if i % 2 else TASK_B, success=i % 3 != 0) for i, n in enumerate(lengths)]
    return make_dataset(root / "rollouts", eps, repo_id="test/fault_rollouts")


def _overrides(url: str, data: Path, cache: Path, concurrency: int = 4) -> list[str]:
    return [
        "curation=ars",
        "curation.rule=zero",
        f"curation.concurrency={concurrency}",
        "curation.scorer.params.max_attempts=2",
        "+curation.scorer.params.loop.max_queries=24",
        "curation.min_completion=0",
        "dataset=lerobot",
        f"dataset.datasets=[{{name: r, repo_id: test/fault_rollouts, root: '{data}', source: rollout}}]",
        f"paths.cache_dir={cache}",
        "progress_bars=false",
        "vlm=openai_compatible",
        f"vlm.base_url={url}",
        "vlm.model=test-model",
        "vlm.api_key_env=ARS_TEST_VLM_KEY",
        "vlm.timeout_s=2",  # a loaded machine's normal replies stay well inside; the slow faults do not
        "vlm.max_retries=3",
        "vlm.backoff_s=0.01",
        "vlm.max_backoff_s=0.05",
        "vlm.max_retry_after_s=0.2",
        "vlm.media_in_tool_messages=true",
        "vlm.concurrency=8",
    ]


def _score_files(cache: Path) -> dict[str, tuple[int, dict]]:
    return {p.name: (p.stat().st_mtime_ns, json.loads(p.read_text())) for p in cache.rglob("r/*.json")}


def _leases(cache: Path) -> list[Path]:
    return list(cache.rglob("*.lease*"))


def test_every_episode_ends_scored_or_failed_with_a_reason_under_the_fault_mix(
    rollouts, tmp_path, monkeypatch
):
    from omegaconf import OmegaConf

    from ars.common.config import compose
    from ars.scoring import stage_curate
    from sim_eval.pipeline import validate

    monkeypatch.setenv("ARS_TEST_VLM_KEY", SECRET)
    faults = FaultMix(
        slow_s=6, retry_after=30, never_finish_frames=NEVER
    )  # a Retry-After of 30 s is capped at 0.2 s
    with ScriptedOpenAIServer(default=faults, api_key=SECRET) as server:
        cfg = compose([*_overrides(server.url, rollouts, tmp_path / "cache"), f"run_dir={tmp_path / 'run'}"])
        OmegaConf.set_struct(cfg, False)
        validate(cfg)
        t0 = time.perf_counter()
        result = stage_curate.run(cfg, tmp_path / "run")
        seconds = time.perf_counter() - t0
    print(f"fault mix over {N_ROLLOUTS} episodes in {seconds:.1f} s: {faults.counts}")
    for name, (_, s) in sorted(_score_files(tmp_path / "cache").items()):
        print(name, s["status"], s["error"])
    assert {"500", "429", "503", "reset", "slow", "malformed arguments", "unknown tool", "text only"} <= set(
        faults.counts
    ), faults.counts
    scores = _score_files(tmp_path / "cache")
    assert len(scores) == N_ROLLOUTS
    failed = {name: s for name, (_, s) in scores.items() if s["status"] != "ok"}
    assert all(s["error"] for s in failed.values())
    never = [
        name
        for name, (_, s) in scores.items()
        if s["extra"].get("attempts") and f"{N_ROLLOUTS - 1:06d}" in name
    ]
    assert never and failed.get(never[0]) is not None, "the never-finishing agent must fail"
    assert "model queries without finishing" in failed[never[0]]["error"]
    assert result["n_failed_episodes"] == len(failed) and len(failed) < N_ROLLOUTS
    for p in [*(tmp_path / "run").rglob("*"), *(tmp_path / "cache").rglob("*")]:
        if p.is_file():
            assert SECRET.encode() not in p.read_bytes(), f"the API key leaked into {p}"
    assert not _leases(tmp_path / "cache")


def test_a_sigkilled_run_restarts_at_once_and_finishes_the_in_flight_episodes_concurrently(
    rollouts, tmp_path
):
    """The first run holds after writing its third score (a hold point: the episode's lease and the other
    in-flight ones are still held) and is SIGKILLed there; the restart takes over the dead run's leases at
    once (it says so: the owner's process is gone, no wait for the lease TTL) and scores the rest."""
    from process_sync import Holds, wait_for

    cache, out = tmp_path / "cache", tmp_path / "out"
    holds = Holds(tmp_path / "holds")
    holds.arm("scoring.episode_written", let_through=2)
    env = {**os.environ, **holds.env, "ARS_TEST_VLM_KEY": SECRET, "PYTHONUNBUFFERED": "1"}
    log = tmp_path / "first.log"
    with ScriptedOpenAIServer(default=ars_reply, api_key=SECRET, latency_s=0.1) as server:
        cmd = [sys.executable, "-m", "ars.score", f"out={out}", *_overrides(server.url, rollouts, cache)]
        with log.open("w") as f:
            first = subprocess.Popen(cmd, cwd=REPO_ROOT, env=env, stdout=f, stderr=subprocess.STDOUT)
        try:
            held = wait_for("its third score", lambda: holds.reached("scoring.episode_written"), first, log)
        finally:
            first.send_signal(signal.SIGKILL)
            first.wait(timeout=60)
        assert held[0]["pid"] == first.pid
        before = _score_files(cache)
        held_leases = _leases(cache)
        assert len(before) == 3 and held_leases, (len(before), held_leases)
        scored = {name.split("-")[0] for name in before}
        owners = {  # the leases of episodes in flight (the held one is scored: its lease is only swept)
            f"{p.parent.name}/{p.name.split('.')[0]}": p.read_text().strip()
            for p in held_leases
            if p.name.split(".")[0] not in scored
        }
        assert owners, "episodes were in flight when the run was killed"
        holds.release("scoring.episode_written")
        server.max_in_flight = 0
        again = subprocess.run(cmd, cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stdout + again.stderr
    after = _score_files(cache)
    scoring_s = json.loads((out / "curate" / "summary.json").read_text())["seconds"]["scoring"]
    print(
        f"killed with {len(before)} scored and {len(held_leases)} leased; the restart scored the other "
        f"{len(after) - len(before)} (the dead run's in-flight ones included) in {scoring_s:.1f} s of "
        f"scoring, up to {server.max_in_flight} requests in flight"
    )
    assert len(after) == N_ROLLOUTS and all(s["status"] == "ok" for _, s in after.values())
    assert all(after[name] == before[name] for name in before), "a finished episode was rescored"
    output = again.stdout + again.stderr
    for episode, owner in owners.items():  # taken over at once: the owner is known gone, no 600 s TTL wait
        line = f"took over the lease of episode {episode} from {owner}: its process on this host is gone"
        assert line in output, output[-3000:]
    leased = {p.name.split(".")[0] for p in held_leases}
    assert leased <= {n.split("-")[0] for n in after}  # the dead run's in-flight episodes are finished
    assert server.max_in_flight > 1  # taken-over episodes run concurrently, not one at a time
    assert not _leases(cache), "lease files were left behind"
    for p in [*out.rglob("*"), *cache.rglob("*")]:
        if p.is_file():
            assert SECRET.encode() not in p.read_bytes(), f"the API key leaked into {p}"
    assert SECRET not in output
