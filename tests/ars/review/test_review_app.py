"""The review application over a real curated run (ARS with the sim_oracle TEST DOUBLE), through HTTP
(Starlette's test client), and the decisions flowing back into a curation with ``curation.review``."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest
from fastapi.testclient import TestClient
from review_run import curate

from ars.common.config import REPO_ROOT
from ars.review.__main__ import open_review
from ars.review.app import make_app


@pytest.fixture(scope="module")
def review(curated, tmp_path_factory):
    _, _, run = curated
    db = tmp_path_factory.mktemp("review_db") / "review.db"
    data, store = open_review(run, str(db))
    return data, store


def test_queue_lists_every_episode_in_priority(review):
    data, store = review
    page = TestClient(make_app(data, store)).get("/")
    assert page.status_code == 200
    order = [int(x) for x in pd.Series(page.text.split('data-index="')[1:]).str.split('"').str[0]]
    assert sorted(order) == sorted(data.episodes) and len(order) == 5
    assert "episodes:" in page.text and "scorer <code>ars</code>" in page.text
    only = TestClient(make_app(data, store)).get("/?outcome=failure&status=ok").text
    assert only.count('class="episode-row"') == 2


def test_episode_page_frames_and_refusals(review):
    data, store = review
    c = TestClient(make_app(data, store))
    rollout = next(i for i, v in data.episodes.items() if v.source == "rollout" and v.events)
    v = data.episodes[rollout]
    page = c.get(f"/episode/{rollout}").text
    assert 'id="scrub"' in page and f'max="{v.last_frame}"' in page and 'id="events"' in page
    assert v.kept and v.events[0]["spans"]  # chunk starts and evidence spans come from the run's files
    jpg = c.get(f"/episode/{rollout}/frame/{v.last_frame}.jpg")
    assert jpg.status_code == 200 and jpg.content[:2] == b"\xff\xd8"
    assert c.get(f"/episode/{rollout}/frame/{v.last_frame + 1}.jpg").status_code == 404
    assert c.get("/episode/999").status_code == 404
    assert c.get("/episode/..%2F..%2Fetc%2Fpasswd").status_code in (404, 422)  # never a path
    before = store.revision()
    bad = c.post(
        f"/episode/{rollout}/decision",
        data={"kind": "correct", "reviewer": "ann", "segments": f"0 {v.last_frame + 5} 0 100"},
    )
    assert (
        bad.status_code == 400 and "refused, nothing stored" in bad.text and f"0..{v.last_frame}" in bad.text
    )
    no_reason = c.post(f"/episode/{rollout}/decision", data={"kind": "exclude", "reviewer": "ann"})
    assert no_reason.status_code == 400 and "needs a reason" in no_reason.text
    assert store.revision() == before


def test_token_is_required_when_set(review):
    data, store = review
    c = TestClient(make_app(data, store, token="s3cret"))
    assert c.get("/").status_code == 401
    assert c.get("/?token=wrong").status_code == 401
    assert c.get("/?token=s3cret").status_code == 200
    assert c.get("/").status_code == 200  # the cookie set with the first request
    assert (
        TestClient(make_app(data, store, token="s3cret"))
        .get("/", headers={"X-Review-Token": "s3cret"})
        .status_code
        == 200
    )


def test_cli_refuses_an_open_address_without_token_and_a_missing_run(tmp_path):
    def cli(*args):
        return subprocess.run(
            [sys.executable, "-m", "ars.review", *args], capture_output=True, text=True, cwd=REPO_ROOT
        )

    open_bind = cli(f"run={tmp_path}", "host=0.0.0.0")
    assert open_bind.returncode == 2 and "give token=<secret>" in open_bind.stderr
    missing = cli(f"run={tmp_path}")
    assert missing.returncode == 2 and "run the curate stage first" in missing.stderr
    assert "Traceback" not in missing.stderr + open_bind.stderr


def test_decisions_flow_back_into_curation(curated, tiny_data, tmp_path):
    """An exclusion and a correction made through the app change a new curation of the same data, from the
    cached scores (nothing is rescored); the review store's revision is recorded."""
    _, _, run = curated
    db = tmp_path / "review.db"
    data, store = open_review(run, str(db))
    c = TestClient(make_app(data, store))
    rollouts = [i for i, v in data.episodes.items() if v.source == "rollout" and v.status == "ok"]
    fix, drop = rollouts[0], rollouts[1]
    last = data.episodes[fix].last_frame
    ok = c.post(
        f"/episode/{fix}/decision",
        data={"kind": "correct", "reviewer": "ann", "segments": f"0 {last} 0 1000"},
    )
    assert ok.status_code == 200 and "In force" in ok.text  # redirected to the page, showing the decision
    c.post(f"/episode/{drop}/decision", data={"kind": "exclude", "reviewer": "bob", "reason": "wrong task"})
    cache = run.parent / "score_cache"
    stamps = {p: p.stat().st_mtime_ns for p in cache.rglob("*.json")}
    cfg, result = curate(tiny_data, tmp_path, f"paths.cache_dir={cache}", f"curation.review={db}")
    assert {p: p.stat().st_mtime_ns for p in cache.rglob("*.json")} == stamps  # nothing rescored
    r = result["review"]
    assert (r["correct"], r["exclude"], r["accept"], r["stale"], r["revision"]) == (1, 1, 0, 0, 2)
    assert result["seconds"]["episodes_scored"] == len(rollouts) - 1
    out = tmp_path / "run" / "curate"
    sel = pd.read_parquet(out / "selection.parquet")
    assert drop not in set(sel.episode_index) and fix in set(sel.episode_index)
    prog = pd.read_parquet(out / "progress.parquet")
    points = prog[prog.episode_index == fix].sort_values("frame_index")["points"].tolist()
    assert points == [round(1000 * f / last) for f in range(last + 1)]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["review"]["excluded_episodes"] == [drop]
    assert "1 curve(s) corrected, 1 episode(s) excluded" in result["markdown"]


@pytest.mark.slow
def test_a_second_scorer_is_compared(curated, tiny_data, tmp_path):
    from ars.review.run_data import RunData

    _, _, run = curated
    curate(tiny_data, tmp_path, "curation=privileged")
    data = RunData.load(run, compare=tmp_path / "run")
    scored = [v for v in data.episodes.values() if v.points is not None]
    assert scored and all(v.second is not None and len(v.second) == v.n_frames for v in scored)
    page = TestClient(make_app(data, open_review(run, str(tmp_path / "r.db"))[1])).get(
        f"/episode/{scored[0].index}"
    )
    assert (
        'id="second"' in page.text and "compared with" not in page.text
    )  # the queue names it, the page draws it


@pytest.mark.slow
def test_the_command_serves_the_run(curated, tmp_path):
    import socket

    import httpx

    _, _, run = curated
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    from process_sync import wait_for

    log = tmp_path / "review.log"
    with log.open("w") as f:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "ars.review",
                f"run={run}",
                f"db={tmp_path / 'r.db'}",
                f"port={port}",
                "token=abc",
            ],
            cwd=REPO_ROOT,
            stdout=f,
            stderr=subprocess.STDOUT,
            text=True,
        )

    def page():
        try:
            return [httpx.get(f"http://127.0.0.1:{port}/?token=abc", timeout=60)]
        except httpx.TransportError:  # not listening yet
            return None

    try:
        (first,) = wait_for("the review page to answer", page, proc, log)
        assert first.status_code == 200 and "Review queue" in first.text
        assert httpx.get(f"http://127.0.0.1:{port}/", timeout=60).status_code == 401
    finally:
        proc.terminate()
        proc.wait(timeout=60)
    out = log.read_text()
    assert "review: 5 episodes" in out and "abc" not in out  # the token is never printed
