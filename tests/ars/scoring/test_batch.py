"""Batch scoring: cache hits, failures recorded and retried, invalid scorer output caught.

The scorers here are TEST DOUBLES (scripted, no model): they exist to exercise the batch machinery.
"""

import os

from ars.data.episode_score import EpisodeScore
from ars.data.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec
from ars.scoring.batch import score_episodes
from ars.scoring.score_cache import ScoreCache


class ScriptedScorer:
    """Test double: linear progress; raises on the episodes listed in ``fail``; counts calls."""

    name = "scripted_test_double"
    version = "0"

    def __init__(self, fail=(), bad_output=False):
        self.fail, self.bad_output, self.calls = set(fail), bad_output, 0

    def provenance(self):
        return {"scorer": self.name, "version": self.version, "bad": self.bad_output}

    def score(self, traj):
        self.calls += 1
        if traj.key.index in self.fail:
            raise RuntimeError("endpoint timed out")
        n = traj.n_frames if not self.bad_output else traj.n_frames - 1
        return EpisodeScore.dense(traj.key.index, [i / max(n - 1, 1) for i in range(n)], self.provenance())


def _setup(tiny_data, tmp_path, scorer):
    cat = EpisodeCatalog(
        [DatasetSpec("r", "test/rollouts", tiny_data["rollouts"])], "observation.images.main", OutcomeSpec()
    )
    return cat, ScoreCache(tmp_path, scorer.provenance())


def test_second_pass_reads_the_cache(tiny_data, tmp_path):
    s = ScriptedScorer()
    cat, cache = _setup(tiny_data, tmp_path, s)
    first = score_episodes(cat.keys(), cat.open, s, cache, progress=False)
    assert s.calls == 3 and all(v.status == "ok" for v in first.values())
    again = score_episodes(cat.keys(), cat.open, s, cache, progress=False)
    assert s.calls == 3
    assert [v.progress for v in again.values()] == [v.progress for v in first.values()]


def test_scorer_errors_are_recorded_and_retried_on_request(tiny_data, tmp_path):
    s = ScriptedScorer(fail={1})
    cat, cache = _setup(tiny_data, tmp_path, s)
    out = score_episodes(cat.keys(), cat.open, s, cache, progress=False)
    failed = out[cat.keys()[1]]
    assert failed.status == "failed" and "endpoint timed out" in failed.error
    s.fail.clear()
    score_episodes(cat.keys(), cat.open, s, cache, progress=False)
    assert s.calls == 3  # failures are cached too ...
    out = score_episodes(cat.keys(), cat.open, s, cache, retry_failed=True, progress=False)
    assert s.calls == 4 and out[cat.keys()[1]].status == "ok"  # ... and retried with retry_failed


def test_output_missing_the_last_frame_is_marked_failed(tiny_data, tmp_path):
    s = ScriptedScorer(bad_output=True)
    cat, cache = _setup(tiny_data, tmp_path, s)
    out = score_episodes(cat.keys(), cat.open, s, cache, progress=False)
    assert all(v.status == "failed" and "must start at 0 and end at" in v.error for v in out.values())


def test_failed_episodes_are_retried_on_reruns_up_to_max_runs(tiny_data, tmp_path):
    s = ScriptedScorer(fail={1})
    cat, cache = _setup(tiny_data, tmp_path, s)
    score_episodes(cat.keys(), cat.open, s, cache, progress=False, max_runs=2)
    out = score_episodes(cat.keys(), cat.open, s, cache, progress=False, max_runs=2)
    assert s.calls == 4 and out[cat.keys()[1]].extra["runs"] == 2  # retried once ...
    score_episodes(cat.keys(), cat.open, s, cache, progress=False, max_runs=2)
    assert s.calls == 4  # ... then left failed


class SlowAsyncScorer(ScriptedScorer):
    """Test double with ``ascore``: sleeps, records how many episodes are in flight at once."""

    def __init__(self, interrupt_at=None):
        super().__init__()
        self.in_flight = self.max_in_flight = 0
        self.interrupt_at, self.per_episode = interrupt_at, {}

    async def ascore(self, traj):
        import asyncio

        self.per_episode[traj.key.index] = self.per_episode.get(traj.key.index, 0) + 1
        if traj.key.index == self.interrupt_at:
            raise KeyboardInterrupt
        self.in_flight += 1
        self.max_in_flight = max(self.max_in_flight, self.in_flight)
        await asyncio.sleep(0.1)
        self.in_flight -= 1
        return self.score(traj)


def _both(tiny_data, tmp_path, scorer):
    cat = EpisodeCatalog(
        [
            DatasetSpec("d", "test/demos", tiny_data["demos"]),
            DatasetSpec("r", "test/rollouts", tiny_data["rollouts"]),
        ],
        "observation.images.main",
        OutcomeSpec(),
    )
    return cat, ScoreCache(tmp_path, scorer.provenance())


def test_concurrent_episodes_and_a_run_interrupted_by_ctrl_c_resumes_without_rescoring(tiny_data, tmp_path):
    import pytest

    s = SlowAsyncScorer(interrupt_at=4)
    cat, cache = _both(tiny_data, tmp_path, s)
    with pytest.raises(KeyboardInterrupt):
        score_episodes(cat.keys(), cat.open, s, cache, progress=False, concurrency=2)
    s.interrupt_at = None
    out = score_episodes(cat.keys(), cat.open, s, cache, progress=False, concurrency=5)
    assert all(v.status == "ok" for v in out.values()) and len(out) == 5
    assert s.per_episode[4] == 2 and all(n == 1 for i, n in s.per_episode.items() if i != 4)
    assert s.max_in_flight >= 2 and not list((cache.dir / "leases").rglob("*.lease"))


def test_leases_keep_workers_apart_and_dead_workers_are_taken_over(tiny_data, tmp_path):
    import os
    import threading
    import time

    from ars.scoring.leases import Leases

    s = ScriptedScorer()
    cat, cache = _setup(tiny_data, tmp_path, s)
    other = Leases(cache.dir / "leases", ttl_s=30, owner="other-host:1")
    keys = cat.keys()
    assert other.acquire(keys[0].dataset, keys[0].local_index)  # a live worker holds episode 0
    dead = Leases(cache.dir / "leases", ttl_s=30, owner="dead-host:2")
    assert dead.acquire(keys[2].dataset, keys[2].local_index)
    old = time.time() - 120
    os.utime(dead.path(keys[2].dataset, keys[2].local_index), (old, old))  # no heartbeat for 2 minutes

    def finish_episode_0():  # the other worker writes its result, then releases its lease
        time.sleep(0.5)
        cache.put(cat.open(keys[0]), ScriptedScorer().score(cat.open(keys[0])))
        other.release(keys[0].dataset, keys[0].local_index)

    t = threading.Thread(target=finish_episode_0)
    t.start()
    out = score_episodes(keys, cat.open, s, cache, progress=False, lease_ttl_s=30, poll_s=0.2)
    t.join()
    assert s.calls == 2  # episodes 1 and 2 (the dead worker's); episode 0 came from the other worker
    assert all(v.status == "ok" for v in out.values())


def test_a_dead_owner_on_this_host_loses_its_lease_at_once_and_sweep_leaves_nothing(tmp_path):
    import socket
    import subprocess
    import sys

    from ars.scoring.leases import Leases, dead_on_this_host

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    dead = f"{socket.gethostname()}:{gone.pid}:0000"
    assert dead_on_this_host(dead) and not dead_on_this_host(f"{socket.gethostname()}:{os.getpid()}:x")
    assert not dead_on_this_host(f"other-host:{gone.pid}:x")  # another host: only the TTL tells
    Leases(tmp_path, ttl_s=600, owner=dead).acquire("d", 1)  # crashed just after taking it
    Leases(tmp_path, ttl_s=600, owner="other-host:1:x").acquire("d", 2)  # alive elsewhere
    me = Leases(tmp_path, ttl_s=600)
    assert me.acquire("d", 1)  # no 10-minute wait for a process known to be dead
    assert not me.acquire("d", 2)
    me.release("d", 1)
    assert me.sweep() == 0 and [p.name for p in tmp_path.rglob("*.lease")] == ["000002.lease"]
    Leases(tmp_path, ttl_s=600, owner=dead).acquire("e", 3)
    Leases(tmp_path, ttl_s=600, owner="other-host:1:x").release("d", 2)
    assert me.sweep() == 1 and not tmp_path.exists()  # stale leases and empty folders are gone


def test_infrastructure_failures_stop_being_retried_after_max_infra_runs(tiny_data, tmp_path):
    class Down(ScriptedScorer):
        def score(self, trajectory):
            s = super().score(trajectory)
            s.status, s.error, s.extra = "failed", "VLMUnavailable: endpoint down", {"infrastructure": True}
            return s

    s = Down()
    cat, cache = _setup(tiny_data, tmp_path, s)
    for _ in range(4):
        out = score_episodes(cat.keys(), cat.open, s, cache, progress=False, max_runs=2, max_infra_runs=3)
    assert s.calls == 3 * len(cat.keys())  # the fourth run retries nothing
    one = next(iter(out.values()))
    assert one.extra["runs"] == 0 and one.extra["infra_runs"] == 3
    assert "failed this episode in 3 runs: given up (curation.max_infra_runs=3" in one.error


def test_sweep_removes_a_lease_left_by_an_earlier_life_of_the_same_owner(tmp_path):
    """A Ray shard's owner name outlives its process: a shard killed after writing a score but before
    releasing the lease leaves it behind; the restarted shard, finding the score cached, never takes the
    lease again, so its sweep must remove it (another owner's fresh lease stays)."""
    from ars.scoring.leases import Leases

    Leases(tmp_path, ttl_s=600, owner="shard-0").acquire("d", 1)  # the killed life
    Leases(tmp_path, ttl_s=600, owner="shard-1").acquire("d", 2)  # another shard, alive
    assert Leases(tmp_path, ttl_s=600, owner="shard-0").sweep() == 1
    assert [p.name for p in tmp_path.rglob("*.lease")] == ["000002.lease"]
