"""Pre- and post-processors of the MLP chunk policy: LeRobot's default pipelines (normalise inputs and
actions with the dataset statistics, batch, device; unnormalise actions)."""

from __future__ import annotations

from typing import Any

import torch
from lerobot.processor import PolicyAction, PolicyProcessorPipeline, make_default_pre_post_processors

from policy.mlp_chunk.configuration_mlp_chunk import MLPChunkConfig


def make_mlp_chunk_pre_post_processors(
    config: MLPChunkConfig, dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    return make_default_pre_post_processors(config, dataset_stats, normalizer_device=config.device)
