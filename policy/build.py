"""Building LeRobot policies from the ``policy`` config group (registry: fails with the known names).

``act_small``: LeRobot's ACT at reduced width, no pretrained backbone, on robot state plus environment
state (object and goal poses), trained from scratch on a CPU. Chunk size = the curation horizon H and
actions executed per inference (``n_action_steps``) <= H.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

POLICIES: dict[str, Callable[..., Any]] = {}


class PolicyConfigError(ValueError):
    pass


@dataclass
class Built:
    """A policy with its LeRobot pre-/post-processor pipelines."""

    policy: Any
    preprocessor: Any
    postprocessor: Any
    extras: dict = field(default_factory=dict)


def register(name: str) -> Callable:
    def deco(fn: Callable) -> Callable:
        POLICIES[name] = fn
        return fn

    return deco


def build_policy(name: str, horizon: int, dims: dict[str, int], stats: dict, params: dict) -> Built:
    if name not in POLICIES:
        raise PolicyConfigError(f"unknown policy {name!r}; known policies: {', '.join(sorted(POLICIES))}")
    try:
        return POLICIES[name](horizon=horizon, dims=dims, stats=stats, **params)
    except TypeError as e:
        raise PolicyConfigError(f"policy.params for {name!r}: {e}") from None


@register("act_small")
def act_small(
    horizon: int,
    dims: dict[str, int],
    stats: dict,
    n_action_steps: int | None = None,
    dim_model: int = 64,
    n_heads: int = 4,
    dim_feedforward: int = 256,
    n_encoder_layers: int = 2,
    n_decoder_layers: int = 1,
    latent_dim: int = 16,
    n_vae_encoder_layers: int = 1,
    use_vae: bool = True,
    dropout: float = 0.1,
    kl_weight: float = 10.0,
    lr: float = 1e-4,
    device: str = "cpu",
) -> Built:
    import torch
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.act.processor_act import make_act_pre_post_processors

    n_action_steps = horizon if n_action_steps is None else int(n_action_steps)
    if not 1 <= n_action_steps <= horizon:
        raise PolicyConfigError(
            f"policy.params.n_action_steps must lie in [1, H={horizon}], got {n_action_steps}"
        )
    cfg = ACTConfig(
        input_features={
            "observation.state": PolicyFeature(FeatureType.STATE, (dims["observation.state"],)),
            "observation.environment_state": PolicyFeature(
                FeatureType.ENV, (dims["observation.environment_state"],)
            ),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (dims["action"],))},
        chunk_size=horizon,
        n_action_steps=n_action_steps,
        dim_model=dim_model,
        n_heads=n_heads,
        dim_feedforward=dim_feedforward,
        n_encoder_layers=n_encoder_layers,
        n_decoder_layers=n_decoder_layers,
        latent_dim=latent_dim,
        n_vae_encoder_layers=n_vae_encoder_layers,
        use_vae=use_vae,
        dropout=dropout,
        kl_weight=kl_weight,
        optimizer_lr=lr,
        optimizer_lr_backbone=lr,
        pretrained_backbone_weights=None,
        device=device,
    )
    policy = ACTPolicy(cfg)
    torch_stats = {k: {s: torch.as_tensor(np.asarray(v)) for s, v in d.items()} for k, d in stats.items()}
    pre, post = make_act_pre_post_processors(cfg, dataset_stats=torch_stats)
    return Built(policy, pre, post)
