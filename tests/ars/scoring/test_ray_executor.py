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

pytest.importorskip("ray")
pytestmark = pytest.mark.slow
N = 4


@pytest.fixture(scope="module")
def rollouts(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("ray_data")
    eps = [dict(n=20 + i % 3, task=TASK_A, success=i % 2 == 0) for i in range(N)]
    return make_dataset(root / "rollouts", eps, repo_id="test/ray_rollouts")


def _cfg(url: str, data: Path, tmp_path: Path, *extra: str):
    from omegaconf import OmegaConf

    from ars.common.config import compose
    from train import validate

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


def test_ray_scoring_survives_a_killed_actor_and_shares_the_cache_with_local_runs(rollouts, tmp_path):
    from ars.scoring import stage_curate

    ray_run = [
        "curation.executor=ray",
        "ray.local_cpus=2",
        "ray.scoring.actors=2",
        "ray.scoring.num_cpus=0.5",
    ]
    killed: dict = {}

    def kill_one_actor_mid_run():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            done = _scores(tmp_path)
            pids = actor_pids("ScoringActor")
            if len(done) >= 1 and pids:
                killed["before"] = done
                os.kill(pids[0], signal.SIGKILL)
                killed["pid"] = pids[0]
                return
            time.sleep(0.05)

    with ScriptedOpenAIServer(default=ars_reply, latency_s=0.05) as server:
        cfg = _cfg(server.url, rollouts, tmp_path, *ray_run)
        killer = threading.Thread(target=kill_one_actor_mid_run)
        killer.start()
        t0 = time.perf_counter()
        result = stage_curate.run(cfg, tmp_path / "run")
        ray_s = time.perf_counter() - t0
        killer.join()
        after = _scores(tmp_path)
        sent = len(server.chat_bodies)
        local = stage_curate.run(_cfg(server.url, rollouts, tmp_path), tmp_path / "run_local")
        assert len(server.chat_bodies) == sent  # the local run found every episode in the Ray run's cache
    print(f"Ray: {N} episodes on 2 actors in {ray_s:.1f} s, one actor killed after {len(killed['before'])}")
    assert killed.get("pid"), "no scoring actor process was found to kill"
    assert len(after) == N and all(s["status"] == "ok" for _, s in after.values())
    assert all(after[k] == v for k, v in killed["before"].items()), "a finished episode was rescored"
    assert result["n_failed_episodes"] == 0 and local["retained_ratio"] == result["retained_ratio"]
    assert not list((tmp_path / "cache").rglob("*.lease*"))


def test_the_breakers_are_shared_by_all_actors():
    """Failures recorded by two workers add up on the board; both see the endpoint out within a refresh."""
    import ray

    from ars.scoring.ray_health import HealthBoard, SharedHealth

    if not ray.is_initialized():
        ray.init(num_cpus=1, include_dashboard=False)
    board = ray.remote(HealthBoard).remote(2)
    a, b = SharedHealth(board, refresh_s=0.0), SharedHealth(board, refresh_s=0.0)
    a.record("http://gpu1/v1", ok=False, reason="HTTP 503")
    b.record("http://gpu1/v1", ok=False, reason="HTTP 503")  # the second in a row, from another worker
    ray.get(board.opened.remote())  # both records have landed (calls from one caller run in order)
    deadline = time.monotonic() + 10
    while not (a.is_open("http://gpu1/v1") and b.is_open("http://gpu1/v1")) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert a.is_open("http://gpu1/v1") and b.is_open("http://gpu1/v1") and not a.is_open("http://gpu2/v1")
    assert "HTTP 503" in b.reason("http://gpu1/v1")
    ray.kill(board)
