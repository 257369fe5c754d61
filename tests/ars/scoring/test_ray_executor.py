"""``curation.executor=ray`` on a local Ray: ARS against the loopback server (a TEST DOUBLE playing the
tool workflow, ``tests/ars_player.py``; no model). A scoring actor SIGKILLed mid-run is restarted by Ray and
its shard finishes without rescoring anything finished; a local rerun then finds every episode in the same
cache (the executors resume each other's work)."""

import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest
from ars_player import ars_reply
from factories import TASK_A, make_dataset
from loopback_server import ScriptedOpenAIServer
from ray_procs import actor_pids

pytestmark = [pytest.mark.ray, pytest.mark.slow]
N = 4


@pytest.fixture(scope="module")
def rollouts(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("ray_data")
    eps = [dict(n=20 + i % 3, task=TASK_A, success=i % 2 == 0) for i in range(N)]
    return make_dataset(root / "rollouts", eps, repo_id="test/ray_rollouts")


def _cfg(url: str, data: Path, tmp_path: Path, *extra: str):
    from omegaconf import OmegaConf

    from ars.common.config import compose
    from sim_eval.pipeline import validate

    cfg = compose(
        [
            "curation=ars",
            "curation.concurrency=4",
            "dataset=lerobot",
            f"dataset.datasets=[{{name: r, repo_id: test/ray_rollouts, root: '{data}', source: rollout}}]",
            f"paths.cache_dir={tmp_path / 'cache'}",
            f"run_dir={tmp_path / 'run'}",
            "progress_bars=false",
            "vlm=openai_compatible",
            f"vlm.base_url={url}",
            "vlm.model=test-model",
            "vlm.backoff_s=0.01",
            "vlm.media_in_tool_messages=true",
            *extra,
        ]
    )
    OmegaConf.set_struct(cfg, False)
    validate(cfg)
    return cfg


def _scores(tmp_path: Path) -> dict[str, tuple[int, dict]]:
    return {
        p.name: (p.stat().st_mtime_ns, json.loads(p.read_text()))
        for p in (tmp_path / "cache").rglob("r/*.json")
    }


@pytest.fixture
def fresh_ray():
    """No Ray in this process before or after the test: the local Ray the stage starts is this test's own,
    so its workers see the environment the test set."""
    import ray

    ray.shutdown()
    yield ray
    ray.shutdown()


SCORED = "scoring.episode_written"  # the hold point after an episode's score is written


def test_ray_scoring_survives_a_killed_actor_and_shares_the_cache_with_local_runs(
    rollouts, tmp_path, monkeypatch, fresh_ray
):
    """Every scoring actor holds after each score it writes while the hold is armed; one held actor is
    SIGKILLed there (mid-shard by construction), then the hold is released."""
    from process_sync import Holds, wait_for

    from ars.scoring import stage_curate

    ray_run = [
        "curation.executor=ray",
        "ray.local_cpus=2",
        "ray.scoring.actors=2",
        "ray.scoring.num_cpus=0.5",
    ]
    holds = Holds(tmp_path / "holds")
    holds.arm(SCORED)
    for k, v in holds.env.items():
        monkeypatch.setenv(k, v)  # the local Ray's workers inherit it
    killed: dict = {}

    def kill_one_held_actor():
        try:
            held = wait_for("a scoring actor held after its first score", lambda: holds.reached(SCORED))
            killed["before"] = _scores(tmp_path)
            killed["is_actor"] = held[0]["pid"] in actor_pids("ScoringActor")
            os.kill(held[0]["pid"], signal.SIGKILL)
            killed["pid"] = held[0]["pid"]
        except BaseException as e:  # noqa: BLE001 - reported by the test below
            killed["error"] = e
        finally:
            holds.release(SCORED)

    with ScriptedOpenAIServer(default=ars_reply, latency_s=0.05) as server:
        cfg = _cfg(server.url, rollouts, tmp_path, *ray_run)
        killer = threading.Thread(target=kill_one_held_actor)
        killer.start()
        t0 = time.perf_counter()
        try:
            result = stage_curate.run(cfg, tmp_path / "run")
        finally:
            holds.release(SCORED)
            killer.join()
        ray_s = time.perf_counter() - t0
        after = _scores(tmp_path)
        sent = len(server.chat_bodies)
        local = stage_curate.run(_cfg(server.url, rollouts, tmp_path), tmp_path / "run_local")
        assert len(server.chat_bodies) == sent  # the local run found every episode in the Ray run's cache
    if "error" in killed:
        raise killed["error"]
    print(f"Ray: {N} episodes on 2 actors in {ray_s:.1f} s, one actor killed after {len(killed['before'])}")
    assert killed.get("pid") and killed["is_actor"], "the held process is a Ray scoring actor"
    assert len(killed["before"]) >= 1
    assert len(after) == N and all(s["status"] == "ok" for _, s in after.values())
    assert all(after[k] == v for k, v in killed["before"].items()), "a finished episode was rescored"
    assert result["n_failed_episodes"] == 0 and local["retained_ratio"] == result["retained_ratio"]
    assert not list((tmp_path / "cache").rglob("*.lease*"))


def test_the_breakers_are_shared_by_all_actors(fresh_ray):
    """Failures recorded by two workers add up on the board; both see the endpoint out within a refresh."""
    from process_sync import wait_for

    from ars.scoring.ray_health import HealthBoard, SharedHealth

    ray = fresh_ray

    ray.init(num_cpus=1, include_dashboard=False)
    board = ray.remote(HealthBoard).remote(2)
    a, b = SharedHealth(board, refresh_s=0.0), SharedHealth(board, refresh_s=0.0)
    a.record("http://gpu1/v1", ok=False, reason="HTTP 503")
    b.record("http://gpu1/v1", ok=False, reason="HTTP 503")  # the second in a row, from another worker
    ray.get(board.opened.remote())  # both records have landed (calls from one caller run in order)
    # the mirrors never wait for the board: poll until both have taken its answer
    wait_for(
        "both workers' mirrors to show gpu1 out",
        lambda: a.is_open("http://gpu1/v1") and b.is_open("http://gpu1/v1"),
    )
    assert a.is_open("http://gpu1/v1") and b.is_open("http://gpu1/v1") and not a.is_open("http://gpu2/v1")
    assert "HTTP 503" in b.reason("http://gpu1/v1")
    ray.kill(board)
