"""Pure parts of the GVL-style baseline: presentation order and its seed, prompt contents, reply parsing,
mapping answers back to time order."""

import pytest

from ars.scorers import gvl_prompt as gp


def _img(i):
    return {"type": "image_url", "image_url": {"url": f"data:image/png;base64,IMG{i}"}}


def test_chronological_keeps_time_order():
    assert gp.presentation([0, 3, 7, 9], "chronological", seed=5) == [0, 3, 7, 9]


def test_shuffled_fixes_the_reference_and_permutes_the_rest_reproducibly():
    frames = list(range(20))
    a = gp.presentation(frames, "shuffled", gp.episode_seed(0, "r", 3))
    assert a[0] == 0 and sorted(a) == frames and a != frames
    assert a == gp.presentation(frames, "shuffled", gp.episode_seed(0, "r", 3))  # same seed, same order
    assert a != gp.presentation(frames, "shuffled", gp.episode_seed(0, "r", 4))  # another episode
    assert a != gp.presentation(frames, "shuffled", gp.episode_seed(1, "r", 3))  # another seed
    assert gp.presentation([0, 5], "shuffled", 1) == [0, 5]  # nothing to permute


def test_episode_seed_is_stable_and_fits_numpy():
    s = gp.episode_seed(0, "rollouts", 12)
    assert s == gp.episode_seed(0, "rollouts", 12) and 0 <= s < 2**63
    assert s != gp.episode_seed(0, "demos", 12)


@pytest.mark.parametrize("frames", [[1, 2, 3], [0, 2, 2], [], [0, 5, 3]])
def test_presentation_refuses_frames_that_are_not_ascending_from_zero(frames):
    with pytest.raises(ValueError, match="ascending and start at the reference"):
        gp.presentation(frames, "chronological", 0)


def test_unknown_order_names_the_choices():
    with pytest.raises(ValueError, match="chronological, shuffled"):
        gp.presentation([0, 1], "reversed", 0)


def test_prompt_has_task_hints_labels_images_and_answer_format():
    msgs = gp.messages(
        "put the cube on the plate", "- the cube is red", "shuffled", [_img(i) for i in range(4)]
    )
    assert msgs[0]["role"] == "system" and "robot" in msgs[0]["content"]
    parts = msgs[1]["content"]
    intro = parts[0]["text"]
    assert intro.startswith("Task: put the cube on the plate\nTask-specific hints:\n- the cube is red")
    assert "4 frames" in intro and "random order" in intro and "0% completion" in intro
    texts = [p["text"] for p in parts if p["type"] == "text"]
    assert texts[1:5] == ["Frame 1 (reference, 0%):", "Frame 2:", "Frame 3:", "Frame 4:"]
    kinds = [p["type"] for p in parts]
    assert kinds == ["text"] + ["text", "image_url"] * 4 + ["text"]  # each label right before its image
    assert [p["image_url"]["url"][-4:] for p in parts if p["type"] == "image_url"] == [
        "IMG0",
        "IMG1",
        "IMG2",
        "IMG3",
    ]
    assert "Frame 2 to Frame 4" in texts[-1] and "Frame <label>: <percent>%" in texts[-1]


def test_chronological_prompt_says_time_order_and_no_hints_block_without_hints():
    intro = gp.messages("stack the blocks", "", "chronological", [_img(0), _img(1)])[1]["content"][0]["text"]
    assert "order they were recorded" in intro and "random" not in intro
    assert "Task-specific hints" not in intro


def test_prompt_needs_two_frames():
    with pytest.raises(ValueError, match="at least one more frame"):
        gp.messages("t", "", "chronological", [_img(0)])


def test_parse_plain_lines():
    assert gp.parse_percentages("Frame 2: 10%\nFrame 3: 55%\nFrame 4: 100%", 4) == {
        2: 10.0,
        3: 55.0,
        4: 100.0,
    }


@pytest.mark.parametrize(
    "text",
    [
        "**Frame 2**: 10%\n- Frame 3 - 55 %\nframe #4 = 100",  # markdown, dashes, no percent sign
        'Here you go.\n{"Frame 2": 10, "Frame 3": 55, "Frame 4": 100}',  # JSON-ish, several on one line
        "Frame 2: 30%\nFrame 2: 10%\nFrame 3: task about half done, 55%\nFrame 4: 100.0%",  # last value wins
        "Frame 1: 0%\nFrame 2: 10%\nFrame 3: 55%\nFrame 4: 100%\nFrame 9: 12%",  # 1 and 9 are ignored
        "Frame 2: 10%\nFrame 3 shows the grasp\nFrame 3: 55%\nFrame 4: 100%",  # mention without a value
    ],
)
def test_parse_tolerates_common_formats(text):
    assert gp.parse_percentages(text, 4) == {2: 10.0, 3: 55.0, 4: 100.0}


def test_parse_keeps_decimals():
    assert gp.parse_percentages("Frame 2: 12.5%", 2) == {2: 12.5}


def test_parse_names_missing_labels():
    with pytest.raises(gp.GvlParseError, match=r"no percentage for 2 of frames 2..5 \(labels 3, 5\)"):
        gp.parse_percentages("Frame 2: 10%\nFrame 4: 40%", 5)


@pytest.mark.parametrize("text", ["", "I cannot tell.", "Frame 2 (t=3): 15"])  # two numbers, no percent sign
def test_parse_fails_on_text_without_values(text):
    with pytest.raises(gp.GvlParseError, match="no percentage"):
        gp.parse_percentages(text, 2)


@pytest.mark.parametrize("value", ["120%", "-5%"])
def test_parse_refuses_values_outside_0_100(value):
    with pytest.raises(gp.GvlParseError, match=r"frame 3: percentage .* outside \[0, 100\]"):
        gp.parse_percentages(f"Frame 2: 10%\nFrame 3: {value}", 3)


def test_answers_are_mapped_back_to_time_order():
    shown = [0, 20, 5, 10]  # label 1 = frame 0, label 2 = frame 20, label 3 = frame 5, label 4 = frame 10
    frames, pct = gp.to_time_order(shown, {2: 90.0, 3: 20.0, 4: 50.0})
    assert frames == [0, 5, 10, 20] and pct == [0.0, 20.0, 50.0, 90.0]
