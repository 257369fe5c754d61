"""Batch scoring: cache hits, failures recorded and retried, invalid scorer output caught.

The scorers here are TEST DOUBLES (scripted, no model): they exist to exercise the batch machinery.
"""

from ars.batch import score_episodes
from ars.lerobot_io import DatasetSpec, EpisodeCatalog, OutcomeSpec
from ars.score_cache import ScoreCache
from ars.scorers.base import EpisodeScore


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
