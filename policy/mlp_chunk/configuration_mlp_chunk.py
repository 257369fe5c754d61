"""Configuration of the MLP action-chunk policy (registered with LeRobot as ``mlp_chunk``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs.policies import PreTrainedConfig
from lerobot.configs.types import NormalizationMode
from lerobot.optim import AdamWConfig

LOSSES = ("mse", "l1")


@PreTrainedConfig.register_subclass("mlp_chunk")
@dataclass
class MLPChunkConfig(PreTrainedConfig):
    """An MLP from [robot state, environment state] (normalised) to ``chunk_size`` actions.

    Args:
        chunk_size: H, actions predicted per inference (the curation horizon).
        n_action_steps: actions executed per inference, 1..H.
        hidden_dims: widths of the hidden layers.
        dropout: dropout after every hidden activation (training only).
        loss: "mse" (the usual BC regression loss: it averages the actions seen in similar states, so bad
            behaviour in the data pulls the policy) or "l1"; padded steps are masked out.
        optimizer_lr, optimizer_weight_decay: AdamW settings; no scheduler.
    """

    n_obs_steps: int = 1
    chunk_size: int = 10
    n_action_steps: int = 5
    hidden_dims: tuple[int, ...] = (256, 256, 256)
    dropout: float = 0.0
    loss: str = "mse"
    optimizer_lr: float = 1e-3
    optimizer_weight_decay: float = 1e-5
    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "STATE": NormalizationMode.MEAN_STD,
            "ENV": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        self.hidden_dims = tuple(int(d) for d in self.hidden_dims)
        if not 1 <= self.n_action_steps <= self.chunk_size:
            raise ValueError(
                f"n_action_steps must lie in [1, chunk_size={self.chunk_size}], got {self.n_action_steps}"
            )
        if self.n_obs_steps != 1:
            raise ValueError(f"mlp_chunk uses one observation step, got n_obs_steps={self.n_obs_steps}")
        if not self.hidden_dims or any(d < 1 for d in self.hidden_dims):
            raise ValueError(f"hidden_dims must be positive widths, got {self.hidden_dims}")
        if self.loss not in LOSSES:
            raise ValueError(f"loss={self.loss!r} is unknown; known losses: {', '.join(LOSSES)}")
        if not 0 <= self.dropout < 1:
            raise ValueError(f"dropout must lie in [0, 1), got {self.dropout}")

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(lr=self.optimizer_lr, weight_decay=self.optimizer_weight_decay)

    def get_scheduler_preset(self) -> None:
        return None

    def validate_features(self) -> None:
        if self.robot_state_feature is None and self.env_state_feature is None:
            raise ValueError("mlp_chunk needs observation.state and/or observation.environment_state inputs")
        if self.action_feature is None:
            raise ValueError("mlp_chunk needs an 'action' output feature")

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> list[int]:
        return list(range(self.chunk_size))

    @property
    def reward_delta_indices(self) -> None:
        return None
