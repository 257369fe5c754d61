"""The small CPU policy (LeRobot ACT): two steps, resume, LeRobot-format checkpoints that LeRobot reloads."""

import json

import numpy as np
import pandas as pd
import pytest

from policy.build import PolicyConfigError, build_policy
from policy.chunk_pools import ChunkPools
from policy.state_chunks import ENV_STATE, STATE, StateChunks, chunk_sample, load_columns
from policy.trainer import TrainSettings, train

ENV_KEYS = ["privileged.object_pos", "privileged.other_pos", "privileged.goal_pos"]
H = 5


@pytest.fixture(scope="module")
def chunks(tiny_data):
    cols = {
        "demos": load_columns("test/demos", tiny_data["demos"], "observation.state", ENV_KEYS),
        "rollouts": load_columns("test/rollouts", tiny_data["rollouts"], "observation.state", ENV_KEYS),
    }
    return StateChunks(cols, H)


def pools():
    rows = []
    for ds, ep_offset, lengths, source in (
        ("demos", 0, [24, 20], "demo"),
        ("rollouts", 2, [30, 26], "rollout"),
    ):
        for local, n in enumerate(lengths):
            for t in range(n - H + 1):
                rows.append((ep_offset + local, t, t % 3 != 0, source, ds, local))
    cols = ["episode_index", "frame_index", "kept", "source", "dataset", "dataset_episode_index"]
    return ChunkPools.from_selection(pd.DataFrame(rows, columns=cols))


def test_chunk_sample_pads_past_the_episode_end(chunks):
    c = chunks.columns["rollouts"]
    s = chunk_sample(c, 2, 2, H)  # the 4-frame rollout: frames 2, 3 then padding
    assert s["action"].shape == (H, 7) and s["action_is_pad"].tolist() == [False, False, True, True, True]
    assert np.array_equal(s["action"][2], s["action"][1])
    assert s[STATE].shape == (9,) and s[ENV_STATE].shape == (9,)
    assert s["task"].startswith("pick up the")


def _build(chunks):
    dims = {STATE: 9, ENV_STATE: 9, "action": 7}
    return build_policy("act_small", H, dims, chunks.stats(), {"dim_model": 32, "dim_feedforward": 64})


def test_two_steps_then_resume_continues_the_stream(chunks, tmp_path):
    s2 = TrainSettings(steps=2, batch_size=4, save_every=1, seed=0, progress=False)
    first = train(tmp_path, _build(chunks), pools(), chunks, s2)
    assert first["steps"] == 2 and first["checkpoints"] == ["000001", "000002"]
    assert sum(first["samples_drawn_this_run"].values()) == 8 and np.isfinite(first["final_loss"])
    s4 = TrainSettings(steps=4, batch_size=4, save_every=2, seed=0, progress=False)
    second = train(tmp_path, _build(chunks), pools(), chunks, s4)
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

    train(tmp_path, _build(chunks), pools(), chunks, TrainSettings(steps=1, batch_size=2, progress=False))
    pm = tmp_path / "checkpoints" / "000001" / "pretrained_model"
    policy = ACTPolicy.from_pretrained(pm)
    built = _build(chunks)
    s = chunks.sample(pools().chunk("rollout", 0))
    batch = built.preprocessor(
        {STATE: torch.as_tensor(s[STATE])[None], ENV_STATE: torch.as_tensor(s[ENV_STATE])[None]}
    )
    policy.eval()
    action = policy.select_action(batch)
    assert action.shape == (1, 7) and torch.isfinite(action).all()


def test_unknown_policy_lists_known_names():
    with pytest.raises(PolicyConfigError, match="known policies: act_small"):
        build_policy("pi0_large", H, {}, {}, {})
