"""``scripts/docs_screenshots.py`` (docs/curation.md's review screenshots): both pages saved as PNGs of the
window's size from the review tests' curated run (ARS with the sim_oracle TEST DOUBLE), the episode chosen
deterministically, and bad arguments refused with exit status 2 and a message."""

from __future__ import annotations

import re
from types import SimpleNamespace

import pytest

from scripts import docs_screenshots as shots

NAMES = ("review_queue.png", "review_episode.png")


@pytest.mark.browser
@pytest.mark.slow
def test_both_pages_are_saved_as_pngs_of_the_window_size(curated, tmp_path, capsys):
    from PIL import Image

    _, _, run = curated
    out = tmp_path / "shots"
    assert shots.main([f"run={run}", f"out={out}"]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(NAMES)  # no temporary file left behind
    for name in NAMES:
        with Image.open(out / name) as im:
            assert (im.format, im.size) == ("PNG", shots.WINDOW)
            im.verify()
    assert not (run / "review.db").exists()  # a throwaway store: the run is not written to
    assert re.search(r"\(episode \d+, frame \d+\)", capsys.readouterr().out)

    assert shots.main([f"run={run}", f"out={out}", "episode=999"]) == 2
    assert "episode=999 is not in this run" in capsys.readouterr().err


def test_the_default_episode_is_a_failed_rollout_with_the_most_events():
    def ep(index, source="rollout", outcome=True, events=0, points=(0, 1000)):
        return SimpleNamespace(
            index=index, source=source, outcome=outcome, events=[{}] * events, points=points
        )

    views = [
        ep(0, source="demo", outcome=False, events=9),
        ep(1, events=7),
        ep(2, outcome=False, events=1),
        ep(3, outcome=False, events=3),
        ep(4, outcome=False, events=3),
        ep(5, outcome=False, events=8, points=None),
    ]
    assert shots.default_episode({v.index: v for v in views}) == 3
    assert shots.default_episode({1: views[1], 0: views[0]}) == 1


def test_bad_arguments_exit_2_with_a_message(tmp_path, monkeypatch, capsys):
    (tmp_path / "run" / "curate").mkdir(parents=True)
    cases = [
        ([], "missing"),
        (["run=x", "colour=red"], "unknown key 'colour'"),
        ([f"run={tmp_path / 'none'}"], "no such directory"),
        ([f"run={tmp_path}"], "has no curate/"),
    ]
    monkeypatch.setattr(shots, "DRIVER", str(tmp_path / "no-chromedriver"))
    cases.append(([f"run={tmp_path / 'run'}"], "no-chromedriver missing"))
    for argv, message in cases:
        assert shots.main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err, (argv, err)
