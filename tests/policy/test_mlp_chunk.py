"""The MLP chunk policy: LeRobot plugin registration, masked loss, chunked execution, checkpoints that the
evaluator's loader reads back with identical actions, and named config errors."""

import numpy as np
import pytest
import torch
from act_helpers import H, pools

from policy.build import PolicyConfigError, build_policy
from policy.state_chunks import ENV_STATE, STATE
from policy.trainer import TrainSettings, train

DIMS = {STATE: 9, ENV_STATE: 9, "action": 7}


def build(chunks, **params):
    return build_policy("mlp_chunk", H, DIMS, chunks.stats(), {"hidden_dims": [32, 32], **params})


def obs(chunks, i=0):
    s = chunks.sample(pools().chunk("rollout", i))
    return {STATE: torch.as_tensor(s[STATE])[None], ENV_STATE: torch.as_tensor(s[ENV_STATE])[None]}


def test_loss_ignores_padded_steps(chunks):
    built = build(chunks)
    s = chunks.sample(pools().chunk("rollout", 0))
    keys = (STATE, ENV_STATE, "action", "action_is_pad")
    batch = {k: torch.as_tensor(np.asarray(s[k]))[None] for k in keys}
    batch = built.preprocessor({**batch, "task": [s["task"]]})
    pred = built.policy.predict_action_chunk(batch)
    assert pred.shape == (1, H, 7)
    batch["action"] = pred.clone()
    batch["action_is_pad"] = torch.zeros(1, H, dtype=torch.bool)
    batch["action_is_pad"][0, -2:] = True
    batch["action"][0, -2:] += 5.0  # wrong only where padded: no loss
    loss, info = built.policy(batch)
    assert loss.item() == pytest.approx(0.0, abs=1e-10) and "mse_loss" in info
    batch["action_is_pad"][:] = False
    assert built.policy(batch)[0].item() > 1.0


def test_select_action_replans_every_n_action_steps(chunks):
    built = build(chunks, n_action_steps=2)
    calls = []
    original = built.policy._chunk
    built.policy._chunk = lambda b: (calls.append(1), original(b))[1]
    batch = built.preprocessor(obs(chunks))
    actions = [built.policy.select_action(batch) for _ in range(5)]
    assert all(a.shape == (1, 7) for a in actions) and len(calls) == 3


def test_trained_checkpoint_reloads_through_the_evaluator_loader(chunks, tmp_path):
    from lerobot.policies.factory import get_policy_class

    from sim_eval.maniskill.policy_rollout import load_policy

    built = build(chunks)
    summary = train(tmp_path, built, pools(), chunks, TrainSettings(steps=3, batch_size=4, progress=False))
    assert summary["checkpoints"] == ["000003"] and np.isfinite(summary["final_loss"])
    pm = tmp_path / "checkpoints" / "000003" / "pretrained_model"
    assert (pm / "config.json").is_file() and (pm / "model.safetensors").is_file()
    assert get_policy_class("mlp_chunk").__name__ == "MLPChunkPolicy"
    policy, pre, post = load_policy(pm)
    built.policy.reset()
    with torch.no_grad():
        a = post(policy.select_action(pre(obs(chunks, 1))))
        b = built.postprocessor(built.policy.select_action(built.preprocessor(obs(chunks, 1))))
    assert a.shape == (1, 7) and torch.allclose(a, b, atol=1e-6)


@pytest.mark.parametrize(
    "params, match",
    [
        ({"n_action_steps": H + 1}, "n_action_steps"),
        ({"loss": "huber"}, "known losses: mse, l1"),
        ({"hidden_dims": [0]}, "hidden_dims"),
        ({"width": 3}, "unexpected keyword"),
    ],
)
def test_bad_params_are_named(chunks, params, match):
    with pytest.raises(PolicyConfigError, match=match):
        build(chunks, **params)
