"""The review pages in a real browser: Debian's headless Chromium driven by Selenium through Debian's
chromedriver (nothing is downloaded), against the real server (uvicorn) over a curated run (ARS with the
sim_oracle TEST DOUBLE). Without Chromium the test skips, except under ``CI=true``, where it fails
(the ``browser`` marker; ``tests/parts.py`` decides).

Set ``ARS_SCREENSHOTS=<folder>`` to keep the screenshots of both pages (of the fixture's solid-colour
frames); docs/curation.md's come from ``scripts/docs_screenshots.py`` on a run of the embedded data.
"""

from __future__ import annotations

import os
import shutil
import socket
import threading
import time
from pathlib import Path

import pytest
from review_run import curate

from ars.review.__main__ import open_review
from ars.review.app import make_app

pytestmark = [pytest.mark.browser, pytest.mark.slow]
CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def server(curated, tmp_path):
    import uvicorn

    _, _, run = curated
    data, store = open_review(run, str(tmp_path / "review.db"))
    port = _free_port()
    srv = uvicorn.Server(
        uvicorn.Config(make_app(data, store), host="127.0.0.1", port=port, log_level="warning")
    )
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 300  # a bound for failures only
    while not srv.started and time.monotonic() < deadline:
        time.sleep(0.05)
    assert srv.started, "the review server did not start"
    yield f"http://127.0.0.1:{port}", data, store
    srv.should_exit = True
    thread.join(timeout=60)


@pytest.fixture
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1300,1100"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service(executable_path=DRIVER), options=opts)
    driver.implicitly_wait(5)
    yield driver
    driver.quit()


def _shot(driver, tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    driver.save_screenshot(str(path))
    assert path.stat().st_size > 10_000
    keep = os.environ.get("ARS_SCREENSHOTS")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(keep) / name)


def test_review_in_a_browser_then_curate_with_it(server, browser, curated, tiny_data, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    url, data, store = server
    d = browser
    wait = WebDriverWait(d, 10)

    # The queue: every episode, the most urgent first; open the top scored rollout.
    d.get(url + "/")
    rows = d.find_elements(By.CSS_SELECTOR, "tr.episode-row")
    assert len(rows) == len(data.episodes) == 5
    order = [int(r.get_attribute("data-index")) for r in rows]
    top = next(i for i in order if data.episodes[i].points is not None)
    v = data.episodes[top]
    d.find_element(By.CSS_SELECTOR, f'tr[data-index="{top}"] a').click()
    wait.until(lambda d: d.find_element(By.ID, "scrub"))
    assert f"Episode {top}" in d.find_element(By.TAG_NAME, "h1").text

    # Scrub frame by frame: the frame, its label and the curve marker follow.
    scrub = d.find_element(By.ID, "scrub")
    scrub.click()
    scrub.send_keys(Keys.HOME)
    for _ in range(3):
        scrub.send_keys(Keys.ARROW_RIGHT)
    wait.until(lambda d: d.find_element(By.ID, "frame-label").text == f"frame 3 / {v.last_frame}")
    img = d.find_element(By.ID, "frame")
    assert img.get_attribute("src").endswith(f"/episode/{top}/frame/3.jpg")
    wait.until(
        lambda d: d.execute_script("return arguments[0].complete && arguments[0].naturalWidth > 0", img)
    )
    x = float(d.find_element(By.ID, "marker").get_attribute("x1"))
    assert x == pytest.approx(3 * 800 / v.last_frame, abs=0.01)
    assert f"scorer {v.points[3]}" in d.find_element(By.ID, "progress-label").text

    # A refused correction: the reason on the page, nothing stored.
    seg = d.find_element(By.ID, "segments")
    seg.send_keys(f"0 {v.last_frame} 0 1500")
    d.find_element(By.CSS_SELECTOR, "#correct-form .reviewer").send_keys("ann")
    d.find_element(By.ID, "correct").click()
    assert "outside 0..1000" in wait.until(lambda d: d.find_element(By.ID, "error")).text
    assert store.revision() == 0

    # A correction, previewed before it is saved.
    seg = d.find_element(By.ID, "segments")
    seg.clear()
    seg.send_keys(f"0 {v.last_frame} 0 1000")
    d.find_element(By.ID, "preview-button").click()
    assert d.find_element(By.ID, "preview").get_attribute("points").count(",") == v.n_frames
    d.find_element(By.ID, "correct").click()
    assert "correct" in wait.until(lambda d: d.find_element(By.ID, "decision")).text
    assert d.find_element(By.ID, "corrected").get_attribute("points")
    d.find_element(By.ID, "scrub").send_keys(Keys.END)  # the page after saving: the correction in force
    _shot(d, tmp_path, "review_episode.png")

    # An exclusion of another scored rollout.
    other = next(i for i in order if i != top and data.episodes[i].points is not None)
    d.get(f"{url}/episode/{other}")
    d.find_element(By.CSS_SELECTOR, "#exclude-form .reviewer").send_keys("bob")
    d.find_element(By.ID, "reason").send_keys("the camera lost the object")
    d.find_element(By.ID, "exclude").click()
    wait.until(lambda d: "exclude" in d.find_element(By.ID, "decision").text)

    # Reloaded, both are there, on their pages and in the queue.
    d.get(f"{url}/episode/{top}")
    assert (
        "correct" in d.find_element(By.ID, "decision").text and "ann" in d.find_element(By.ID, "history").text
    )
    d.get(f"{url}/episode/{other}")
    assert "the camera lost the object" in d.find_element(By.ID, "decision").text
    d.get(url + "/?decision=none")
    shown = {int(r.get_attribute("data-index")) for r in d.find_elements(By.CSS_SELECTOR, "tr.episode-row")}
    assert top not in shown and other not in shown and len(shown) == 3
    d.get(url + "/")
    _shot(d, tmp_path, "review_queue.png")

    # A curation with the review store reflects both, from the cached scores.
    _, result = curate(
        tiny_data,
        tmp_path,
        f"paths.cache_dir={curated[2].parent / 'score_cache'}",
        f"curation.review={store.path}",
    )
    assert (result["review"]["correct"], result["review"]["exclude"]) == (1, 1)
    assert result["review"]["excluded_episodes"] == [other]
