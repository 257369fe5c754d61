"""The causal progress model (``ars.distill``, LeRobot reward-model type ``ars_progress``): causality, online
stepping against whole-episode scoring, the save/load round trip through LeRobot's factory, output ranges,
and the named errors of bad inputs. A tiny random model on 16 px frames, CPU only."""

from __future__ import annotations

import json

import pytest
import torch

from ars.common.errors import ArsError
from ars.distill import ProgressConfig, ProgressModel, ProgressRewardModel
from ars.distill.errors import (
    MissingCamera,
    NotAProgressModel,
    NotReset,
    PrivilegedInput,
    ProgressConfigError,
    UnseenTask,
)

MAIN, WRIST, STATE = "observation.images.main", "observation.images.wrist", "observation.state"
TASKS = ["put the bowl on the plate", "open the drawer"]
T, K, D, PX = 7, 3, 3, 16
# The online path runs the same arithmetic on a batch of 1 where the episode path runs a batch of T, and the
# CPU kernels may block (and so round) a batch differently: equal up to float32 rounding, not bit for bit.
ONLINE_ATOL = 1e-6


def tiny_config(**overrides) -> ProgressConfig:
    kwargs = dict(
        camera_keys=[MAIN, WRIST],
        state_key=STATE,
        state_dim=D,
        image_size=PX,
        tasks=TASKS,
        frame_stack=K,
        ensemble=4,
        conv_channels=(4, 8),
        frame_dim=8,
        state_hidden=8,
        task_dim=4,
        head_hidden=(16,),
        device="cpu",
    )
    return ProgressConfig(**(kwargs | overrides))


@pytest.fixture(autouse=True)
def deterministic():
    threads, strict = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    yield
    torch.use_deterministic_algorithms(strict)
    torch.set_num_threads(threads)


@pytest.fixture
def model() -> ProgressRewardModel:
    torch.manual_seed(0)
    m = ProgressRewardModel(tiny_config())
    m.set_state_stats(torch.tensor([0.5, -1.0, 2.0]), torch.tensor([1.0, 2.0, 0.5]))
    return m.eval()


@pytest.fixture
def episode() -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    frames = {
        key: torch.randint(0, 256, (T, 3, PX, PX), dtype=torch.uint8, generator=g) for key in (MAIN, WRIST)
    }
    return frames, torch.randn(T, D, generator=g)


def _perturbed(episode, key: str, frame: int) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    frames, state = {k: v.clone() for k, v in episode[0].items()}, episode[1].clone()
    if key == STATE:
        state[frame] += 1.0
    else:
        frames[key][frame] = 255 - frames[key][frame]
    return frames, state


# -- (1) causality -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("key", [MAIN, WRIST, STATE])
def test_output_at_t_is_bit_identical_whatever_comes_after_t(model, episode, key):
    base_p, base_u = model.progress_and_uncertainty(*episode, TASKS[0])
    for t in range(T - 1):
        frames, state = episode[0], episode[1]
        for later in range(t + 1, T):
            frames, state = _perturbed((frames, state), key, later)
        p, u = model.progress_and_uncertainty(frames, state, TASKS[0])
        assert torch.equal(p[: t + 1], base_p[: t + 1]) and torch.equal(u[: t + 1], base_u[: t + 1]), t
        assert not torch.equal(p[t + 1 :], base_p[t + 1 :])  # ... and the later outputs did see the change


@pytest.mark.parametrize("key", [MAIN, WRIST, STATE])
def test_output_at_t_changes_with_every_frame_of_its_stack(model, episode, key):
    """Frames t-k+1..t (frame 0 standing in before the start) are read; older frames are outside the stack."""
    base_p, _ = model.progress_and_uncertainty(*episode, TASKS[0])
    for t in range(T):
        for j in range(t + 1):
            p, _ = model.progress_and_uncertainty(*_perturbed(episode, key, j), TASKS[0])
            in_stack = j > t - K
            assert (p[t] != base_p[t]).item() == in_stack, (t, j)


# -- (2) online == whole episode ---------------------------------------------------------------------------


def test_stepping_online_gives_the_whole_episode_scores(model, episode):
    frames, state = episode
    online = ProgressModel(model)
    for task in (TASKS[0], TASKS[1], TASKS[0]):  # reset clears the frames of the previous episode
        p, u = model.progress_and_uncertainty(frames, state, task)
        online.reset(task)
        steps = torch.tensor([online.step({k: v[t] for k, v in frames.items()}, state[t]) for t in range(T)])
        assert online.frame_index == T - 1 and online.step_seconds > 0
        torch.testing.assert_close(steps[:, 0], p, atol=ONLINE_ATOL, rtol=0)
        torch.testing.assert_close(steps[:, 1], u, atol=ONLINE_ATOL, rtol=0)


# -- (3) save / load through LeRobot's factory -------------------------------------------------------------


def test_save_then_load_by_type_name_through_lerobot_gives_identical_outputs(model, episode, tmp_path):
    from lerobot.rewards.factory import (
        get_reward_model_class,
        make_reward_model,
        make_reward_model_config,
        make_reward_pre_post_processors,
    )

    model.save_pretrained(tmp_path / "m")
    assert get_reward_model_class("ars_progress") is ProgressRewardModel
    loaded = get_reward_model_class("ars_progress").from_pretrained(tmp_path / "m")
    assert isinstance(loaded.config, ProgressConfig) and loaded.config.tasks == TASKS
    for a, b in zip(
        model.progress_and_uncertainty(*episode, TASKS[1]),
        loaded.progress_and_uncertainty(*episode, TASKS[1]),
        strict=True,
    ):
        assert torch.equal(a, b)
    assert torch.equal(loaded.state_std, model.state_std)  # the state statistics travel with the weights

    cfg = make_reward_model_config(
        "ars_progress", **vars(tiny_config()) | {"pretrained_path": str(tmp_path / "m")}
    )
    assert type(cfg) is ProgressConfig
    again = make_reward_model(cfg)
    assert torch.equal(
        again.progress_and_uncertainty(*episode, TASKS[1])[0],
        model.progress_and_uncertainty(*episode, TASKS[1])[0],
    )
    pre, post = make_reward_pre_post_processors(cfg)
    assert pre is not None and post is not None
    assert ProgressModel.load(tmp_path / "m").model.config.frame_stack == K


# -- (4) outputs -------------------------------------------------------------------------------------------


def test_compute_reward_is_one_progress_in_0_1_per_item_and_matches_the_episode(model, episode):
    frames, state = episode
    p, u = model.progress_and_uncertainty(frames, state, TASKS[0])
    ts = [0, 1, 4, 6]  # LeRobot's stack t-k+1..t, clamped at the episode start
    rows = [[max(0, t - K + 1 + j) for j in range(K)] for t in ts]
    batch = {k: v[torch.tensor(rows)] for k, v in frames.items()} | {STATE: state[torch.tensor(rows)]}
    batch["task"] = [TASKS[0]] * len(ts)
    reward = model.compute_reward(batch)
    assert reward.shape == (len(ts),) and bool(((reward >= 0) & (reward <= 1)).all())
    torch.testing.assert_close(reward, p[ts], atol=ONLINE_ATOL, rtol=0)
    torch.testing.assert_close(model.compute_uncertainty(batch), u[ts], atol=ONLINE_ATOL, rtol=0)
    single = {k: v[:, -1] for k, v in batch.items() if k != "task"} | {"task": TASKS[1]}  # no time axis
    assert model.compute_reward(single).shape == (len(ts),)


def test_uncertainty_is_positive_and_zero_exactly_when_the_heads_agree(model, episode):
    _, u = model.progress_and_uncertainty(*episode, TASKS[0])
    assert bool((u > 0).all())
    with torch.no_grad():
        for w in [*model.heads.weights, *model.heads.biases]:
            w.copy_(w[:1].expand_as(w))
    p, u = model.progress_and_uncertainty(*episode, TASKS[0])
    assert torch.equal(u, torch.zeros(T))
    assert torch.equal(p, model.episode_head_probabilities(*episode, TASKS[0])[:, 0].detach())


def test_forward_is_the_mean_of_the_heads_mse_under_their_bootstrap_masks(model, episode):
    frames, state = episode
    batch = {k: v[:4] for k, v in frames.items()} | {STATE: state[:4], "task": TASKS[0]}
    batch["progress"] = torch.tensor([0.0, 0.3, 0.6, 1.0])
    batch["progress_head_mask"] = torch.tensor(
        [[1, 0, 1, 1], [1, 1, 0, 1], [0, 1, 1, 1], [1, 1, 1, 0]]
    ).float()
    model.train()
    loss, info = model(batch)
    probs = model.batch_head_probabilities(batch)
    err = (probs - batch["progress"][:, None]).square() * batch["progress_head_mask"]
    torch.testing.assert_close(loss, (err.sum(0) / batch["progress_head_mask"].sum(0)).mean())
    loss.backward()
    assert model.encoder.convs[0].weight.grad.abs().sum() > 0 and info["loss"] == pytest.approx(loss.item())


# -- (5) bad inputs ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "overrides",
    [
        {"camera_keys": [MAIN, "privileged.overhead"]},
        {"state_key": "privileged.object_pose"},
        {"input_features": {"privileged.object_pose": None}},
    ],
)
def test_privileged_inputs_are_refused(overrides):
    with pytest.raises(PrivilegedInput, match="only what a real robot records") as e:
        tiny_config(**overrides)
    assert isinstance(e.value, ArsError) and isinstance(e.value, ValueError)


@pytest.mark.parametrize(
    "overrides",
    [
        {"ensemble": 0},
        {"frame_stack": 0},
        {"image_size": 0},
        {"head_hidden": (16, 0)},
        {"tasks": []},
        {"tasks": ["a", "a"]},
    ],
)
def test_bad_sizes_and_vocabularies_are_named_errors(overrides):
    with pytest.raises(ProgressConfigError):
        tiny_config(**overrides)


def test_a_task_of_known_words_is_read_even_if_never_seen_whole(model, episode):
    """Tasks are embedded as the mean of their words: a new combination of known words is accepted
    (case and punctuation aside), and changes the output."""
    p_new, _ = model.progress_and_uncertainty(*episode, "Open the plate.")
    p_old, _ = model.progress_and_uncertainty(*episode, TASKS[1])
    assert p_new.shape == p_old.shape and not torch.equal(p_new, p_old)
    same, _ = model.progress_and_uncertainty(*episode, "open THE drawer!")
    assert torch.equal(same, p_old)


def test_an_unseen_word_says_which_and_where_the_known_ones_come_from(model, episode):
    with pytest.raises(
        UnseenTask, match=r"'stack', 'cups' never appeared in the 2 task string\(s\) of its training"
    ) as e:
        model.progress_and_uncertainty(*episode, "stack the cups")
    assert isinstance(e.value, KeyError) and "config.tasks" in str(e.value)
    with pytest.raises(UnseenTask):
        ProgressModel(model).reset("stack the cups")


def test_a_camera_missing_from_the_batch_lists_the_keys_it_has(model, episode):
    frames, state = episode
    batch = {MAIN: frames[MAIN][:2], STATE: state[:2], "task": TASKS[0]}
    with pytest.raises(
        MissingCamera, match=rf"reads '{WRIST}'.*it has: observation.images.main, observation.state, task"
    ):
        model.compute_reward(batch)
    with pytest.raises(MissingCamera, match="it has: observation.images.main"):
        model.progress_and_uncertainty({MAIN: frames[MAIN]}, state, TASKS[0])


def test_a_folder_that_is_not_a_saved_model_is_a_named_error(model, tmp_path):
    from lerobot.rewards.factory import get_reward_model_class

    cls = get_reward_model_class("ars_progress")
    (tmp_path / "empty").mkdir()
    with pytest.raises(NotAProgressModel, match="no config.json, model.safetensors"):
        cls.from_pretrained(tmp_path / "empty")
    with pytest.raises(NotAProgressModel, match="is not a folder"):
        cls.from_pretrained(tmp_path / "nowhere" / "model")
    model.save_pretrained(tmp_path / "other")
    cfg = json.loads((tmp_path / "other" / "config.json").read_text())
    (tmp_path / "other" / "config.json").write_text(json.dumps(cfg | {"type": "sarm"}))
    with pytest.raises(NotAProgressModel, match="holds a 'sarm' model"):
        cls.from_pretrained(tmp_path / "other")


def test_stepping_before_reset_is_a_named_error(model, episode):
    with pytest.raises(NotReset, match="reset"):
        ProgressModel(model).step({k: v[0] for k, v in episode[0].items()}, episode[1][0])
