"""TEST-ONLY: exercise LeRobot's π0.5 code path on a reduced random model (see tiny_pi05.py).

Run in a fresh process with HF_HOME pointing at a cache holding the tiny tokenizer and HF_HUB_OFFLINE=1:
    python tests/policy/pi05_smoke.py OUT_DIR
Prints one JSON line: parameter count, losses, reload check, action shape.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from tiny_pi05 import tiny_pi05_sizes  # noqa: E402

H, CAM = 5, "observation.images.main"


def main(out: Path) -> None:
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.pi05.configuration_pi05 import PI05Config
    from lerobot.policies.pi05.modeling_pi05 import PI05Policy
    from lerobot.policies.pi05.processor_pi05 import make_pi05_pre_post_processors

    torch.manual_seed(0)
    cfg = PI05Config(
        input_features={
            CAM: PolicyFeature(FeatureType.VISUAL, (3, 28, 28)),
            "observation.state": PolicyFeature(FeatureType.STATE, (9,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (7,))},
        chunk_size=H,
        n_action_steps=H,
        image_resolution=(28, 28),
        tokenizer_max_length=48,
        num_inference_steps=2,
        dtype="float32",
        device="cpu",
    )
    stats = {
        "observation.state": {
            "q01": -torch.ones(9),
            "q99": torch.ones(9),
            "mean": torch.zeros(9),
            "std": torch.ones(9),
        },
        "action": {"q01": -torch.ones(7), "q99": torch.ones(7), "mean": torch.zeros(7), "std": torch.ones(7)},
    }
    with tiny_pi05_sizes():
        policy = PI05Policy(cfg)
        pre, post = make_pi05_pre_post_processors(cfg, dataset_stats=stats)
        n_params = sum(p.numel() for p in policy.parameters())
        batch = {
            CAM: torch.rand(2, 3, 28, 28),
            "observation.state": torch.rand(2, 9) * 2 - 1,
            "action": torch.rand(2, H, 7) * 2 - 1,
            "action_is_pad": torch.zeros(2, H, dtype=torch.bool),
            "task": ["pick up the red cube and place it on the target"] * 2,
        }
        opt = torch.optim.AdamW(policy.parameters(), lr=1e-3)
        losses = []
        for _ in range(2):
            loss, _ = policy.forward(pre(dict(batch)))
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(float(loss))
        pm = out / "pretrained_model"
        policy.save_pretrained(pm)
        pre.save_pretrained(pm)
        post.save_pretrained(pm)
        reloaded = PI05Policy.from_pretrained(pm)
        sd1, sd2 = policy.state_dict(), reloaded.state_dict()
        same = sd1.keys() == sd2.keys() and all(torch.equal(sd1[k], sd2[k]) for k in sd1)
        reloaded.eval()
        from lerobot.policies.factory import make_pre_post_processors

        pre2, post2 = make_pre_post_processors(
            reloaded.config, pretrained_path=str(pm)
        )  # reload processors too
        obs = {k: v[:1] for k, v in batch.items() if k.startswith("observation")} | {
            "task": batch["task"][:1]
        }
        with torch.no_grad():
            action = post2(reloaded.select_action(pre2(obs)))
    print(
        json.dumps(
            {"params": n_params, "losses": losses, "reload_equal": same, "action_shape": list(action.shape)}
        )
    )


if __name__ == "__main__":
    main(Path(sys.argv[1]))
