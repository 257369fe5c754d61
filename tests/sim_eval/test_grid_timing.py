"""The grid's schedule figures (issue 29): idle core time from the jobs' start and end times, the job
timing files a sweep leaves, and the simulation-process count checked up front."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sim_eval.grid_timing import idle_share, max_concurrent, read_jobs


def _job(start: float, end: float) -> dict:
    return {"start": start, "end": end}


def test_idle_share_counts_the_core_seconds_no_job_ran_in():
    jobs = [_job(0, 10), _job(0, 6), _job(6, 10)]  # two cores busy for all 10 s
    assert idle_share(jobs, 0, 10, 2)["idle_share"] == 0.0
    tail = idle_share([_job(0, 10), _job(0, 5)], 0, 10, 2)  # one core idle for the last 5 s
    assert tail["idle_core_s"] == 5.0 and tail["idle_share"] == 0.25 and tail["most_at_once"] == 2
    late = idle_share([_job(2, 10), _job(2, 10)], 0, 10, 2)  # start-up before the first job is idle too
    assert late["idle_share"] == 0.2
    assert idle_share([], 0, 0, 2)["idle_share"] is None
    with pytest.raises(ValueError, match="cores"):
        idle_share(jobs, 0, 10, 0)


def test_max_concurrent_treats_touching_jobs_as_sequential():
    assert max_concurrent([_job(0, 5), _job(5, 9), _job(1, 4)]) == 2


def test_read_jobs_keeps_the_jobs_of_this_call(tmp_path: Path):
    for name, start in (("vanilla/seed_0", 100.0), ("vanilla/seed_1", 50.0), ("privileged/seed_0", 120.0)):
        d = tmp_path / name
        d.mkdir(parents=True)
        (d / "job_timing.json").write_text(json.dumps({"start": start, "end": start + 30, "pid": 1}))
    jobs = read_jobs(tmp_path, since=90.0)
    assert [j["job"] for j in jobs] == ["vanilla/seed_0", "privileged/seed_0"]


@pytest.mark.parametrize("workers", [0, 65, 1.5])
def test_a_bad_worker_count_is_named_with_its_range(workers):
    from ars.common.cli_args import ArgError
    from sim_eval.datagen.benchmark_data import BenchmarkArgs

    with pytest.raises(ArgError, match=r"workers=.*1\.\.64"):
        BenchmarkArgs(Path("d"), workers=workers)


def test_the_worker_count_is_not_part_of_the_data_identity():
    from sim_eval.datagen.benchmark_data import BenchmarkArgs, fingerprint, params

    one, two = BenchmarkArgs(Path("d"), workers=1), BenchmarkArgs(Path("d"), workers=2)
    assert fingerprint(params(one)) == fingerprint(params(two))
