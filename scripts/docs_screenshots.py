"""The review pages' screenshots in docs/ (docs/curation.md), from a curated run of the embedded data.

    python scripts/docs_screenshots.py run=<run dir> [out=docs] [episode=<global episode index>] [frame=<n>]

``run`` is a run of ``python train.py curation=ars_ref vlm=sim_oracle ...`` (the sim_oracle is a scripted
TEST DOUBLE of a VLM, not a model: its curves are not ARS results); the frames come from the run's
datasets. The script serves the run with the review application (uvicorn, loopback, a throwaway review
store, so the run is not written to), opens the queue page and one episode page in Debian's headless
Chromium through Debian's chromedriver (nothing is downloaded), and writes ``review_queue.png`` and
``review_episode.png`` into ``out``, each atomically. The queue page shows the run path as given: give a
path relative to the repository (``outputs/...``). By default the episode is the first scored rollout that
failed, with the most events (then the lowest index), shown at its middle frame.
"""

from __future__ import annotations

import os
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from ars.common.cli_args import Arg, ArgError, parse  # noqa: E402

CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
WINDOW = (1300, 1100)  # the browser test's window
READY_S = 120.0  # a bound for failures only: decoding an episode's frames comes first
SPEC = {
    "run": Arg(str, help="a curated run directory (python train.py curation=ars_ref vlm=sim_oracle ...)"),
    "out": Arg(str, "docs", "the folder for review_queue.png and review_episode.png"),
    "episode": Arg(int, -1, "the global episode index of the episode page; -1: a failed rollout's"),
    "frame": Arg(int, -1, "the frame the episode page shows; -1: the middle one"),
}


class ScreenshotError(ValueError):
    """Something this script cannot work with (named, with the fix)."""


class PageNotReady(ScreenshotError):
    """A page did not reach the state the screenshot waits for (exit status 1, not a usage error)."""


def default_episode(episodes: dict) -> int:
    """The episode whose curve is worth showing: scored rollouts first, failed ones first, the most
    events first, then the lowest index (deterministic)."""
    if not episodes:
        raise ScreenshotError("the run has no episodes to show")

    def key(v):
        return (v.points is None, v.source != "rollout", v.outcome is not False, -len(v.events), v.index)

    return min(episodes.values(), key=key).index


def _check_parts() -> None:
    missing = [p for p in (CHROMIUM, DRIVER) if not Path(p).exists()]
    if missing:
        raise ScreenshotError(
            f"{', '.join(missing)} missing: apt-get install -y chromium chromium-driver (Debian's; "
            "nothing is downloaded)"
        )
    try:
        import selenium.webdriver  # noqa: F401
    except ImportError:
        raise ScreenshotError("selenium is not installed: it is in the `dev` extra (make setup)") from None


def _check_run(run: Path) -> None:
    if not run.is_dir():
        raise ScreenshotError(
            f"run={run}: no such directory; give a run of `python train.py curation=ars_ref vlm=sim_oracle`"
        )
    if not (run / "curate").is_dir():
        raise ScreenshotError(f"run={run} has no curate/: run the curate stage first (`python train.py ...`)")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Server:
    """The review application on a loopback port, in a thread; ``stop()`` ends it."""

    def __init__(self, app) -> None:
        import uvicorn

        self.port = _free_port()
        config = uvicorn.Config(app, host="127.0.0.1", port=self.port, log_level="warning")
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, daemon=True)

    def start(self) -> str:
        self.thread.start()
        deadline = time.monotonic() + READY_S
        while not self.server.started and self.thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.05)
        if not self.server.started:
            raise ScreenshotError(f"the review server did not start on 127.0.0.1:{self.port}")
        return f"http://127.0.0.1:{self.port}"

    def stop(self) -> None:
        self.server.should_exit = True
        if self.thread.is_alive():
            self.thread.join(timeout=60)


def _browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--hide-scrollbars"):
        opts.add_argument(a)
    opts.add_argument(f"--window-size={WINDOW[0]},{WINDOW[1]}")
    driver = webdriver.Chrome(service=Service(executable_path=DRIVER), options=opts)
    # The window's size includes its frame; the page's viewport, and so each screenshot, is set exactly.
    metrics = {"width": WINDOW[0], "height": WINDOW[1], "deviceScaleFactor": 1, "mobile": False}
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", metrics)
    return driver


def _save(driver, path: Path) -> None:
    """The viewport as a PNG at ``path``, atomically (a temporary file beside it, then a rename)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(driver.get_screenshot_as_png())
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would stay on the renamed file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _wait(driver, what: str, condition) -> None:
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        WebDriverWait(driver, READY_S).until(condition)
    except TimeoutException:
        raise PageNotReady(f"{driver.current_url}: waited {READY_S:.0f} s for {what}") from None


def shoot(url: str, data, index: int, frame: int, out: Path) -> None:
    """Both pages in one headless Chromium, each saved once ready (the browser test's conditions)."""
    from selenium.webdriver.common.by import By

    v = data.episodes[index]
    driver = _browser()
    try:
        driver.get(url + "/")
        _wait(
            driver,
            f"{len(data.episodes)} queue rows",
            lambda d: len(d.find_elements(By.CSS_SELECTOR, "tr.episode-row")) == len(data.episodes),
        )
        _save(driver, out / "review_queue.png")

        driver.get(f"{url}/episode/{index}")
        _wait(driver, "the scrubber", lambda d: d.find_elements(By.ID, "scrub"))
        scrub = driver.find_element(By.ID, "scrub")
        driver.execute_script(
            "arguments[0].value = arguments[1]; arguments[0].dispatchEvent(new Event('input'))", scrub, frame
        )
        label = f"frame {frame} / {v.last_frame}"
        _wait(driver, f"the label {label!r}", lambda d: d.find_element(By.ID, "frame-label").text == label)
        if v.has_frames:
            src = f"/episode/{index}/frame/{frame}.jpg"
            _wait(
                driver,
                f"the image {src}",
                lambda d: d.execute_script(
                    "const i = document.getElementById('frame');"
                    "return i.src.endsWith(arguments[0]) && i.complete && i.naturalWidth > 0",
                    src,
                ),
            )
        _save(driver, out / "review_episode.png")
    finally:
        driver.quit()


def main(argv: list[str]) -> int:
    from ars.curation.review_store import ReviewStoreError
    from ars.review.run_data import RunDataError

    try:
        a = parse(argv, SPEC)
        run, out = Path(a["run"]), Path(a["out"])
        _check_run(run)
        _check_parts()
        from ars.review.__main__ import open_review
        from ars.review.app import make_app

        with tempfile.TemporaryDirectory(prefix="docs_screenshots_") as tmp:
            data, store = open_review(run, str(Path(tmp) / "review.db"))
            index = a["episode"] if a["episode"] >= 0 else default_episode(data.episodes)
            if index not in data.episodes:
                raise ScreenshotError(
                    f"episode={index} is not in this run; its episodes: {sorted(data.episodes)}"
                )
            v = data.episodes[index]
            frame = a["frame"] if a["frame"] >= 0 else v.last_frame // 2
            if frame > v.last_frame:
                raise ScreenshotError(f"frame={frame} is outside episode {index}'s frames 0..{v.last_frame}")
            data.run = run  # the queue page shows data.run: the path as given, not the resolved one
            out.mkdir(parents=True, exist_ok=True)
            server = _Server(make_app(data, store))
            try:
                shoot(server.start(), data, index, frame, out)
            finally:
                server.stop()
    except (ArgError, ScreenshotError, RunDataError, ReviewStoreError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1 if isinstance(e, PageNotReady) else 2
    print(
        f"screenshots of {run} (episode {index}, frame {frame}): {out / 'review_queue.png'}, "
        f"{out / 'review_episode.png'}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
