"""Pure parts of TOPReward: the prefix plan, the prompt, reading log P("True") from top log-probs (and the
floor when it is not listed), both output conventions."""

import math

import numpy as np
import pytest

from ars.scorers import topreward_plan as tp
from ars.vlm.reply import TokenLogprob


def test_default_plan_is_every_prefix_with_every_frame():
    plan = tp.plan_prefixes(4)
    assert [p.end for p in plan] == [0, 1, 2, 3, 4]
    assert [p.shown for p in plan] == [(0,), (0, 1), (0, 1, 2), (0, 1, 2, 3), (0, 1, 2, 3, 4)]


def test_stride_always_scores_the_last_frame_and_max_frames_subsamples():
    plan = tp.plan_prefixes(10, stride=4, max_frames=3)
    assert [p.end for p in plan] == [0, 4, 8, 10]
    assert [p.shown for p in plan] == [(0,), (0, 2, 4), (0, 4, 8), (0, 5, 10)]
    assert all(p.shown[-1] == p.end for p in plan)


def test_single_frame_episode_has_one_prefix():
    assert tp.plan_prefixes(0) == [tp.Prefix(0, (0,))]


@pytest.mark.parametrize("args", [(-1,), (5, 0), (5, 1, 0)])
def test_bad_plan_settings_raise(args):
    with pytest.raises(ValueError, match="stride >= 1"):
        tp.plan_prefixes(*args)


def test_prompt_has_the_task_then_frames_then_the_question():
    imgs = [{"type": "image_url", "image_url": {"url": f"data:image/png;base64,{i}"}} for i in range(3)]
    (msg,) = tp.messages("open the drawer", "- the drawer is the top one", imgs)
    parts = msg["content"]
    assert [p["type"] for p in parts] == ["text", "image_url", "image_url", "image_url", "text"]
    assert "Task: open the drawer\nTask-specific hints:\n- the drawer is the top one" in parts[0]["text"]
    assert "True or False" in parts[-1]["text"] and "last frame" in parts[-1]["text"]
    two = tp.messages("open the drawer", "- the drawer is the top one", imgs[:2])[0]["content"]
    assert two[0] == parts[0]  # the same text before the frames for every prefix (prefix caching)


def test_true_is_read_from_the_listed_alternatives():
    tok = TokenLogprob("False", -0.2, (("False", -0.2), ("True", -1.8), ("Yes", -4.0)))
    got = tp.true_logprob(tok)
    assert got.listed and got.raw == pytest.approx(-1.8) and got.bound is None


def test_whitespace_variants_of_true_are_summed():
    tok = TokenLogprob("True", math.log(0.5), (("True", math.log(0.5)), (" True", math.log(0.25))))
    assert tp.true_logprob(tok).raw == pytest.approx(math.log(0.75))


def test_sampled_token_counts_even_when_not_in_top():
    assert tp.true_logprob(TokenLogprob("True", -0.05, ())).raw == pytest.approx(-0.05)


def test_true_not_listed_takes_the_floor_and_keeps_the_bound():
    tok = TokenLogprob("False", -0.01, (("False", -0.01), ("No", -6.5), ("false", -9.0)))
    got = tp.true_logprob(tok)
    assert not got.listed and got.raw == -30.0 and got.bound == -9.0
    assert tp.true_logprob(TokenLogprob("true", -0.3, ())).raw == -30.0  # case matters: "true" is not "True"


def test_first_token_refuses_missing_logprobs_and_thinking():
    with pytest.raises(tp.LogprobsMissing, match="--max-logprobs"):
        tp.first_token(None, None)
    with pytest.raises(tp.LogprobsMissing):
        tp.first_token((), None)
    with pytest.raises(tp.AnswerNotFirst, match="vlm.thinking=false"):
        tp.first_token((TokenLogprob("<think>", -0.1),), None)
    with pytest.raises(tp.AnswerNotFirst):
        tp.first_token((TokenLogprob("True", -0.1),), "let me look at the frames")
    assert tp.first_token((TokenLogprob("True", -0.1),), None).token == "True"


def test_both_normalisations():
    raw = [-30.0, -15.0, -0.5, 0.0, -45.0]
    lin, clipped = tp.to_progress(raw, "linear")
    np.testing.assert_allclose(lin, [0.0, 0.5, 29.5 / 30, 1.0, 0.0])
    assert clipped == 1  # -45 is below the -30 clip
    prob, _ = tp.to_progress(raw, "prob")
    np.testing.assert_allclose(prob, np.exp(raw))
    with pytest.raises(ValueError, match="linear, prob"):
        tp.to_progress(raw, "minmax")
