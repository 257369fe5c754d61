"""The MLP action-chunk policy: [state, env state] -> (H, action_dim), executed ``n_action_steps`` at a time.

Inputs arrive normalised by the preprocessor (``processor_mlp_chunk``); the predicted chunk is in
normalised action units and the postprocessor maps it back.
"""

from __future__ import annotations

from collections import deque

import torch
from lerobot.policies.pretrained import PreTrainedPolicy
from torch import Tensor, nn

from policy.mlp_chunk.configuration_mlp_chunk import MLPChunkConfig

STATE = "observation.state"
ENV_STATE = "observation.environment_state"
ACTION = "action"


class MLPChunkPolicy(PreTrainedPolicy):
    config_class = MLPChunkConfig
    name = "mlp_chunk"

    def __init__(self, config: MLPChunkConfig, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.inputs = [k for k in (STATE, ENV_STATE) if k in config.input_features]
        width = sum(int(config.input_features[k].shape[0]) for k in self.inputs)
        self.action_dim = int(config.action_feature.shape[0])
        layers: list[nn.Module] = []
        for d in config.hidden_dims:
            layers += [nn.Linear(width, d), nn.GELU()]
            if config.dropout > 0:
                layers.append(nn.Dropout(config.dropout))
            width = d
        layers.append(nn.Linear(width, config.chunk_size * self.action_dim))
        self.net = nn.Sequential(*layers)
        self.reset()

    def get_optim_params(self) -> list:
        return [{"params": [p for p in self.parameters() if p.requires_grad]}]

    def reset(self) -> None:
        self._queue: deque[Tensor] = deque(maxlen=self.config.n_action_steps)

    def _chunk(self, batch: dict[str, Tensor]) -> Tensor:
        x = torch.cat([batch[k].float().flatten(1) for k in self.inputs], dim=-1)
        return self.net(x).view(x.shape[0], self.config.chunk_size, self.action_dim)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, H, action_dim) in normalised action units."""
        self.eval()
        return self._chunk(batch)

    def needs_observation(self) -> bool:
        """Whether the next :meth:`select_action` reads its batch (the queue is empty: a new chunk is
        predicted); otherwise it returns the next queued action and a rollout may skip building the
        observation."""
        return not self._queue

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, action_dim): the next action of the current chunk; a new chunk when the queue is empty."""
        self.eval()
        if not self._queue:
            chunk = self._chunk(batch)[:, : self.config.n_action_steps]
            self._queue.extend(chunk.transpose(0, 1))
        return self._queue.popleft()

    def forward(self, batch: dict[str, Tensor], reduction: str = "mean") -> tuple[Tensor, dict]:
        """Masked regression loss of the predicted chunk against ``action`` (B, H, action_dim)."""
        pred = self._chunk(batch)
        target = batch[ACTION]
        err = (pred - target).pow(2) if self.config.loss == "mse" else (pred - target).abs()
        valid = (~batch["action_is_pad"]).unsqueeze(-1).to(err.dtype) if "action_is_pad" in batch else None
        if valid is None:
            valid = torch.ones_like(err[..., :1])
        per_sample = (err * valid).sum(dim=(1, 2)) / (valid.sum(dim=(1, 2)) * err.shape[-1]).clamp_min(1)
        loss = per_sample if reduction == "none" else per_sample.mean()
        return loss, {f"{self.config.loss}_loss": float(per_sample.mean().detach())}
