"""Benchmark: the review page on a run of 1,000 scored episodes (issue target: the queue renders in < 1 s).

Makes (once, reused) a LeRobot dataset of 1,000 short rollouts without video (LeRobot's own writer, the
test fixtures' scripted pick-and-place states, a third of them failures), curates it with the real curate
stage (``curation=privileged``: progress from the recorded simulator state, no model), then serves
``python -m ars.review``'s application with uvicorn and times over loopback HTTP: loading the run, the
queue page (first request and median of ``repeats``), an episode page; and, when Debian's Chromium is
installed, the queue's load in a real browser (navigation timing, median of 5). There is no peer to put
beside it: none of the anchors has a review page. Run:

    .venv/bin/python bench/bench_review.py [episodes=1000] [repeats=10] [out=outputs/bench_review] [shots=DIR]
"""

from __future__ import annotations

import json
import shutil
import socket
import statistics
import sys
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before tests/: its tests/ars folder must not shadow the package
sys.path.append(str(ROOT / "tests"))  # the fixture states (factories.pick_place_states)
TARGET_S = 1.0


def make_rollouts(root: Path, n: int) -> Path:
    """``n`` rollouts of 10..20 frames without video, written with LeRobot's writer (reused when there)."""
    from factories import CAMERA, TASK_A, TASK_B, features, pick_place_states
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    done = root / "made.json"
    if done.is_file() and json.loads(done.read_text()) == {"episodes": n}:
        return root
    shutil.rmtree(root, ignore_errors=True)
    feats = {k: v for k, v in features().items() if k != CAMERA}
    ds = LeRobotDataset.create("bench/review_rollouts", 10, feats, root=root, use_videos=False)
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    for e in range(n):
        length = int(rng.integers(10, 21))
        states = pick_place_states(length, success=bool(e % 3))
        task = TASK_A if e % 2 else TASK_B
        for i in range(length):
            frame = {
                "observation.state": np.full(9, i, np.float32),
                "action": np.full(7, 0.1 * i, np.float32),
                "task": task,
            }
            frame |= {k: v[i] if v.dtype == bool else v[i].astype(np.float32) for k, v in states.items()}
            ds.add_frame(frame)
        ds.save_episode()
        if time.perf_counter() - t0 > 5 and e % 100 == 99:
            print(f"  dataset: {e + 1}/{n} episodes", flush=True)
    ds.finalize()
    done.write_text(json.dumps({"episodes": n}))
    return root


def curate(data: Path, out: Path) -> Path:
    from omegaconf import OmegaConf

    from ars.common.config import compose
    from ars.reports import run_report
    from ars.scoring import stage_curate
    from sim_eval.pipeline import validate

    run = out / "run"
    cfg = compose(
        [
            "dataset=lerobot",
            "dataset.datasets=[{name: rollouts, repo_id: bench/review_rollouts, "
            f"root: '{data}', source: rollout}}]",
            "curation=privileged",
            "curation.horizon=5",
            f"paths.data_dir={out}",
            f"run_dir={run}",
            "progress_bars=false",
        ]
    )
    OmegaConf.set_struct(cfg, False)
    validate(cfg)
    result = stage_curate.run(cfg, run)
    run_report.write(run, OmegaConf.to_container(cfg, resolve=True), {"curate": result})
    return run


def serve(app) -> tuple[str, object]:
    import uvicorn

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    threading.Thread(target=srv.run, daemon=True).start()
    while not srv.started:
        time.sleep(0.05)
    return f"http://127.0.0.1:{port}", srv


def browser_load(url: str, repeats: int, shots: str) -> list[float] | None:
    if not Path("/usr/bin/chromium").exists() or not Path("/usr/bin/chromedriver").exists():
        return None
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1300,1000"):
        opts.add_argument(a)
    d = webdriver.Chrome(service=Service(executable_path="/usr/bin/chromedriver"), options=opts)
    try:
        out = []
        for _ in range(repeats):
            d.get(url + "/")
            t = d.execute_script(
                "const n = performance.getEntriesByType('navigation')[0]; "
                "return [n.duration, n.loadEventEnd];"
            )
            out.append(t[0] / 1000.0)
        if shots:
            Path(shots).mkdir(parents=True, exist_ok=True)
            d.save_screenshot(str(Path(shots) / "review_queue_1000.png"))
        return out
    finally:
        d.quit()


def main(argv: list[str]) -> int:
    import httpx

    from ars.common.cli_args import Arg, parse
    from ars.review.__main__ import open_review
    from ars.review.app import make_app

    a = parse(
        argv,
        {
            "episodes": Arg(int, 1000),
            "repeats": Arg(int, 10),
            "out": Arg(str, "outputs/bench_review"),
            "shots": Arg(str, ""),
        },
    )
    out = Path(a["out"]).resolve()
    t0 = time.perf_counter()
    data_dir = make_rollouts(out / "rollouts", a["episodes"])
    t_data = time.perf_counter() - t0
    t0 = time.perf_counter()
    run = curate(data_dir, out)
    t_curate = time.perf_counter() - t0
    print(
        f"data {t_data:.1f} s, curate stage {t_curate:.1f} s ({a['episodes']} episodes, curation=privileged)"
    )
    t0 = time.perf_counter()
    (out / "review.db").unlink(missing_ok=True)
    data, store = open_review(run, str(out / "review.db"))
    t_load = time.perf_counter() - t0
    url, srv = serve(make_app(data, store))
    with httpx.Client(timeout=60) as c:

        def get(path: str) -> tuple[float, int]:
            t = time.perf_counter()
            r = c.get(url + path)
            r.raise_for_status()
            return time.perf_counter() - t, len(r.content)

        first, size = get("/")
        queue = [get("/")[0] for _ in range(a["repeats"])]
        ep = [get(f"/episode/{i}")[0] for i in list(data.episodes)[: a["repeats"]]]
    rows = sum(1 for _ in data.episodes)
    browser = browser_load(url, 5, a["shots"])
    srv.should_exit = True
    med = statistics.median(queue)
    print(f"\nreview page, {rows} scored episodes (2 cores; target: the queue renders in < {TARGET_S:.0f} s)")
    print(f"  load the run (start-up)     {t_load:7.2f} s")
    print(f"  queue, first request        {first * 1000:7.0f} ms  ({size / 1e6:.2f} MB of HTML)")
    verdict = "PASS" if med < TARGET_S else "FAIL"
    print(
        f"  queue, median of {len(queue):<3d}        {med * 1000:7.0f} ms  "
        f"target < {TARGET_S * 1000:.0f} ms: {verdict}"
    )
    print(f"  episode page, median of {len(ep):<3d} {statistics.median(ep) * 1000:7.0f} ms")
    if browser is None:
        print(
            "  Chromium: not installed (apt-get install -y chromium chromium-driver), browser timing skipped"
        )
        ok = med < TARGET_S
    else:
        b = statistics.median(browser)
        verdict = "PASS" if b < TARGET_S else "FAIL"
        print(
            f"  queue in Chromium (navigation to load event), median of 5: {b * 1000:.0f} ms  target < "
            f"{TARGET_S * 1000:.0f} ms: {verdict}"
        )
        ok = med < TARGET_S and b < TARGET_S
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
