"""Building LeRobot policies from the ``policy`` config group (registry: fails with the known names).

``pi05``: LeRobot's π0.5 on the scorer camera and robot state, from a local pretrained folder or a warm HF
cache (``lerobot/pi05_base``, ``lerobot/pi05_libero_base``), chunk size = H, bf16 and gradient
checkpointing as options; ``pretrained: null`` starts from random weights. The GPU path.

``mlp_chunk``: a small MLP action-chunk policy (``policy/mlp_chunk``, registered with LeRobot) on robot state
plus environment state: trains in about a minute on a CPU, for the curation benchmark and the demo.

``act``: LeRobot's ACT on the configured cameras (``policy.cameras``) plus robot state, the policy for a
lab's own data: camera names, image sizes and widths come from the dataset. The ResNet backbone starts from
random init unless ``pretrained_backbone_weights`` names torchvision weights (a GPU machine's setting).

``act_small``: LeRobot's ACT at reduced width, no pretrained backbone, on robot state plus environment
state (object and goal poses), trained from scratch on a CPU. Chunk size = the curation horizon H and
actions executed per inference (``n_action_steps``) <= H.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ars.common.errors import ArsError
from ars.common.registry import Registry, UnknownName


class PolicyConfigError(ArsError, ValueError):
    """Bad ``policy.*`` settings; the message names the key and what is accepted."""


class UnknownPolicy(UnknownName, PolicyConfigError):
    """A ``policy.name`` no builder is registered under; the message lists the known ones."""


# name -> builder(horizon=, dims=, stats=, **policy.params) -> Built; a plugin adds one with @register(name)
POLICIES: Registry[Callable[..., Any]] = Registry(
    "policy", "policy.name", plural="policies", error=UnknownPolicy
)


@dataclass
class Built:
    """A policy with its LeRobot pre-/post-processor pipelines."""

    policy: Any
    preprocessor: Any
    postprocessor: Any
    extras: dict = field(default_factory=dict)


def register(name: str) -> Callable:
    """Decorator: register a policy builder under ``name`` (``policy.name``)."""
    return POLICIES.register(name)


def _action_steps(horizon: int, n_action_steps: int | None) -> int:
    """Actions executed per inference: H by default, at most H (DESIGN.md, Horizon)."""
    n = horizon if n_action_steps is None else int(n_action_steps)
    if not 1 <= n <= horizon:
        raise PolicyConfigError(f"policy.params.n_action_steps must lie in [1, H={horizon}], got {n}")
    return n


def _torch_stats(stats: dict) -> dict:
    import torch

    return {k: {s: torch.as_tensor(np.asarray(v)) for s, v in d.items()} for k, d in stats.items()}


def camera_args(name: str, cameras: list[str]) -> dict[str, Any]:
    """The builder's camera argument for the resolved ``cameras``: ``cameras=`` for a builder that reads
    several (act), ``camera=`` for one that reads one (pi05); the builder's signature says which."""
    import inspect

    takes = inspect.signature(POLICIES.get(name)).parameters
    if "cameras" in takes:
        return {"cameras": list(cameras)}
    if "camera" in takes:
        if len(cameras) != 1:
            raise PolicyConfigError(
                f"policy={name} reads one camera, but policy.cameras resolves to {list(cameras)}; set "
                "policy.cameras=null (dataset.camera) or a one-camera list"
            )
        return {"camera": cameras[0]}
    return {}


def build_policy(name: str, horizon: int, dims: dict[str, int], stats: dict, params: dict) -> Built:
    builder = POLICIES.get(name)
    try:
        return builder(horizon=horizon, dims=dims, stats=stats, **params)
    except TypeError as e:
        raise PolicyConfigError(f"policy.params for {name!r}: {e}") from None


# The parameters both ACT builders take under their ACTConfig names (each builder has its own defaults).
ACT_FIELDS = (
    "dim_model",
    "n_heads",
    "dim_feedforward",
    "n_encoder_layers",
    "n_decoder_layers",
    "latent_dim",
    "n_vae_encoder_layers",
    "use_vae",
    "dropout",
    "kl_weight",
    "temporal_ensemble_coeff",
)


def _act_fields(args: dict[str, Any]) -> dict[str, Any]:
    """The :data:`ACT_FIELDS` of a builder's arguments (its ``locals()``), as ACTConfig keyword arguments."""
    return {k: args[k] for k in ACT_FIELDS}


def _build_act(
    name: str, inputs: dict, action_dim: int, horizon: int, n_action_steps: int | None, stats: dict, **config
):
    """An ACT policy and its processors for ``inputs`` ({key: PolicyFeature}); ``config``: ACTConfig fields.

    An ACTConfig that LeRobot refuses (a bad backbone, an odd head count) is a PolicyConfigError."""
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.act.processor_act import make_act_pre_post_processors

    try:
        cfg = ACTConfig(
            input_features=inputs,
            output_features={"action": PolicyFeature(FeatureType.ACTION, (int(action_dim),))},
            chunk_size=horizon,
            n_action_steps=_action_steps(horizon, n_action_steps),
            **config,
        )
    except (ValueError, NotImplementedError) as e:
        raise PolicyConfigError(f"policy.params for {name!r}: {e}") from None
    policy = ACTPolicy(cfg)
    pre, post = make_act_pre_post_processors(cfg, dataset_stats=_torch_stats(stats))
    return Built(policy, pre, post)


def _feature(kind: str, shape) -> Any:
    from lerobot.configs.types import FeatureType, PolicyFeature

    return PolicyFeature(getattr(FeatureType, kind), tuple(int(x) for x in shape))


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
    temporal_ensemble_coeff: float | None = None,
    device: str = "cpu",
) -> Built:
    """The state-only ACT of the embedded scene (``observation.state``, ``observation.environment_state``)."""
    inputs = {
        "observation.state": _feature("STATE", (dims["observation.state"],)),
        "observation.environment_state": _feature("ENV", (dims["observation.environment_state"],)),
    }
    return _build_act(
        "act_small",
        inputs,
        dims["action"],
        horizon,
        n_action_steps,
        stats,
        **_act_fields(locals()),
        optimizer_lr=lr,
        optimizer_lr_backbone=lr,
        pretrained_backbone_weights=None,
        device=device,
    )


@register("act")
def act(
    horizon: int,
    dims: dict,
    stats: dict,
    cameras: list[str] | tuple[str, ...] | None = None,
    n_action_steps: int | None = None,
    dim_model: int = 512,
    n_heads: int = 8,
    dim_feedforward: int = 3200,
    n_encoder_layers: int = 4,
    n_decoder_layers: int = 1,
    latent_dim: int = 32,
    n_vae_encoder_layers: int = 4,
    use_vae: bool = True,
    dropout: float = 0.1,
    kl_weight: float = 10.0,
    vision_backbone: str = "resnet18",
    pretrained_backbone_weights: str | None = None,
    replace_final_stride_with_dilation: bool = False,
    lr: float = 1e-5,
    lr_backbone: float | None = None,
    weight_decay: float = 1e-4,
    temporal_ensemble_coeff: float | None = None,
    device: str | None = None,
) -> Built:
    """The camera + state ACT. ``dims``: each camera's (C, H, W), ``observation.state`` and ``action``
    widths (ImageChunks.dims); every camera in ``dims`` unless ``cameras`` names some."""
    import torch

    state, action = "observation.state", "action"
    cams = list(cameras) if cameras else [k for k in dims if k not in (state, action)]
    if not cams:
        raise PolicyConfigError("policy=act needs at least one camera (policy.cameras)")
    missing = [c for c in cams if c not in dims or len(tuple(dims[c])) != 3]
    if missing:
        raise PolicyConfigError(f"policy=act: no (C, H, W) for camera(s) {missing}; have {sorted(dims)}")
    inputs = {c: _feature("VISUAL", dims[c]) for c in cams}
    if state in dims:
        inputs[state] = _feature("STATE", tuple(dims[state]))
    return _build_act(
        "act",
        inputs,
        tuple(dims[action])[0],
        horizon,
        n_action_steps,
        stats,
        **_act_fields(locals()),
        vision_backbone=vision_backbone,
        pretrained_backbone_weights=pretrained_backbone_weights,
        replace_final_stride_with_dilation=replace_final_stride_with_dilation,
        optimizer_lr=lr,
        optimizer_lr_backbone=lr if lr_backbone is None else lr_backbone,
        optimizer_weight_decay=weight_decay,
        device=device or ("cuda" if torch.cuda.is_available() else "cpu"),
    )


@register("mlp_chunk")
def mlp_chunk(
    horizon: int,
    dims: dict[str, int],
    stats: dict,
    n_action_steps: int | None = None,
    hidden_dims: list[int] | tuple[int, ...] = (256, 256, 256),
    dropout: float = 0.0,
    loss: str = "mse",
    lr: float = 1e-3,
    weight_decay: float = 1e-5,
    device: str = "cpu",
) -> Built:
    from lerobot.configs.types import FeatureType, PolicyFeature

    from policy.mlp_chunk.configuration_mlp_chunk import MLPChunkConfig
    from policy.mlp_chunk.modeling_mlp_chunk import MLPChunkPolicy
    from policy.mlp_chunk.processor_mlp_chunk import make_mlp_chunk_pre_post_processors

    inputs = {"observation.state": PolicyFeature(FeatureType.STATE, (dims["observation.state"],))}
    if dims.get("observation.environment_state"):
        inputs["observation.environment_state"] = PolicyFeature(
            FeatureType.ENV, (dims["observation.environment_state"],)
        )
    try:
        cfg = MLPChunkConfig(
            input_features=inputs,
            output_features={"action": PolicyFeature(FeatureType.ACTION, (dims["action"],))},
            chunk_size=horizon,
            n_action_steps=_action_steps(horizon, n_action_steps),
            hidden_dims=tuple(hidden_dims),
            dropout=dropout,
            loss=loss,
            optimizer_lr=lr,
            optimizer_weight_decay=weight_decay,
            device=device,
        )
    except ValueError as e:
        raise PolicyConfigError(f"policy.params for 'mlp_chunk': {e}") from None
    policy = MLPChunkPolicy(cfg)
    pre, post = make_mlp_chunk_pre_post_processors(cfg, dataset_stats=_torch_stats(stats))
    return Built(policy, pre, post)


def resolve_pretrained(pretrained: str) -> Path:
    """A local folder, or a repo id found in the local HF cache; never downloads."""
    p = Path(pretrained).expanduser()
    if p.is_dir():
        if not (p / "config.json").is_file():
            raise PolicyConfigError(f"policy.params.pretrained={pretrained}: no config.json in that folder")
        return p
    from huggingface_hub import constants, snapshot_download
    from huggingface_hub.errors import LocalEntryNotFoundError

    try:
        return Path(snapshot_download(pretrained, local_files_only=True))
    except (LocalEntryNotFoundError, ValueError, OSError):
        raise PolicyConfigError(
            f"pi05 weights not found: {pretrained!r} is not a local folder and is not in the HF cache "
            f"({constants.HF_HUB_CACHE}). On a machine with hub access run "
            f"`huggingface-cli download {pretrained}` (or copy its pretrained_model folder here) and set "
            "policy.params.pretrained=/path/to/pretrained_model"
        ) from None


@register("pi05")
def pi05(
    horizon: int,
    dims: dict,
    stats: dict,
    camera: str = "observation.images.main",
    pretrained: str | None = "lerobot/pi05_base",
    n_action_steps: int | None = None,
    dtype: str = "bfloat16",
    gradient_checkpointing: bool = True,
    empty_cameras: int = 0,
    freeze_vision_encoder: bool = False,
    train_expert_only: bool = False,
    device: str | None = None,
    **overrides,
) -> Built:
    import torch
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.pi05.configuration_pi05 import PI05Config
    from lerobot.policies.pi05.modeling_pi05 import PI05Policy
    from lerobot.policies.pi05.processor_pi05 import make_pi05_pre_post_processors

    n_action_steps = _action_steps(horizon, n_action_steps)
    settings = dict(
        input_features={
            camera: PolicyFeature(FeatureType.VISUAL, tuple(dims[camera])),
            "observation.state": PolicyFeature(FeatureType.STATE, tuple(dims["observation.state"])),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, tuple(dims["action"]))},
        chunk_size=horizon,
        n_action_steps=n_action_steps,
        dtype=dtype,
        gradient_checkpointing=gradient_checkpointing,
        empty_cameras=empty_cameras,
        freeze_vision_encoder=freeze_vision_encoder,
        train_expert_only=train_expert_only,
        device=device or ("cuda" if torch.cuda.is_available() else "cpu"),
        **overrides,
    )
    if pretrained:
        path = resolve_pretrained(pretrained)
        cfg = PI05Config.from_pretrained(path)
        for k, v in settings.items():
            setattr(cfg, k, v)
        policy = PI05Policy.from_pretrained(path, config=cfg)
    else:
        cfg = PI05Config(**settings)
        policy = PI05Policy(cfg)
    torch_stats = _torch_stats(stats)
    pre, post = make_pi05_pre_post_processors(policy.config, dataset_stats=torch_stats)
    return Built(policy, pre, post)
