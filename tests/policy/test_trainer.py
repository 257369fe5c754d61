"""The small CPU policy (LeRobot ACT): two steps, resume, LeRobot-format checkpoints that LeRobot reloads."""

import json

import numpy as np
import pytest
from act_helpers import H, build_act, pools

from policy.build import PolicyConfigError, build_policy
from policy.state_chunks import ENV_STATE, STATE, chunk_sample
from policy.trainer import TrainSettings, train


def test_chunk_sample_pads_past_the_episode_end(chunks):
    c = chunks.columns["rollouts"]
    s = chunk_sample(c, 2, 2, H)  # the 4-frame rollout: frames 2, 3 then padding
    assert s["action"].shape == (H, 7) and s["action_is_pad"].tolist() == [False, False, True, True, True]
    assert np.array_equal(s["action"][2], s["action"][1])
    assert s[STATE].shape == (9,) and s[ENV_STATE].shape == (9,)
    assert s["task"].startswith("pick up the")


def test_two_steps_then_resume_continues_the_stream(chunks, tmp_path):
    s2 = TrainSettings(steps=2, batch_size=4, save_every=1, seed=0, progress=False)
    first = train(tmp_path, build_act(chunks), pools(), chunks, s2)
    assert first["steps"] == 2 and first["checkpoints"] == ["000001", "000002"]
    assert sum(first["samples_drawn_this_run"].values()) == 8 and np.isfinite(first["final_loss"])
    s4 = TrainSettings(steps=4, batch_size=4, save_every=2, seed=0, progress=False)
    second = train(tmp_path, build_act(chunks), pools(), chunks, s4)
    assert second["resumed_from"].endswith("000002") and second["steps"] == 4
    assert sum(second["samples_drawn_this_run"].values()) == 8
    state = json.loads((tmp_path / "checkpoints" / "000004" / "training_state" / "sampler.json").read_text())
    assert state["position"] == 16
    losses = [json.loads(x)["step"] for x in (tmp_path / "loss.jsonl").read_text().splitlines()]
    assert losses == [1, 2, 3, 4]
    assert list((tmp_path / "tb").iterdir())


def test_checkpoint_loads_with_lerobot_and_acts(chunks, tmp_path):
    import torch
    from lerobot.policies.act.modeling_act import ACTPolicy

    train(tmp_path, build_act(chunks), pools(), chunks, TrainSettings(steps=1, batch_size=2, progress=False))
    pm = tmp_path / "checkpoints" / "000001" / "pretrained_model"
    policy = ACTPolicy.from_pretrained(pm)
    built = build_act(chunks)
    s = chunks.sample(pools().chunk("rollout", 0))
    batch = built.preprocessor(
        {STATE: torch.as_tensor(s[STATE])[None], ENV_STATE: torch.as_tensor(s[ENV_STATE])[None]}
    )
    policy.eval()
    action = policy.select_action(batch)
    assert action.shape == (1, 7) and torch.isfinite(action).all()


def test_unknown_policy_lists_known_names():
    with pytest.raises(PolicyConfigError, match="known policies: act, act_small"):
        build_policy("pi0_large", H, {}, {}, {})
