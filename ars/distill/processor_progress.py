"""Pre- and post-processors of the progress model, found by LeRobot's reward-model factory by type name.

``lerobot.rewards.factory.make_reward_pre_post_processors`` looks a plugin's factory up as
``make_<type>_pre_post_processors`` in the config's module path with ``configuration_`` replaced by
``processor_``, hence the name below. The model normalises state and scales pixels itself (its buffers are
saved with it), so the pipelines only move tensors: to the model's device before, to the CPU after.

Note: LeRobot's default batch -> transition conversion keeps ``observation.*``, ``action``, ``next.reward``,
padding flags and a fixed set of metadata keys (``task``, ``index``, ...); other keys, such as a training
target ``progress``, do not pass through the preprocessor, so a training loop that uses it must carry the
target under a kept key (``config.target_key``) or add it back after preprocessing.
"""

from __future__ import annotations

from typing import Any

import torch
from lerobot.processor import (
    DeviceProcessorStep,
    PolicyAction,
    PolicyProcessorPipeline,
    policy_action_to_transition,
    transition_to_policy_action,
)
from lerobot.utils.constants import POLICY_POSTPROCESSOR_DEFAULT_NAME, POLICY_PREPROCESSOR_DEFAULT_NAME

from ars.distill.configuration_progress import ProgressConfig


def make_ars_progress_pre_post_processors(
    config: ProgressConfig, dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """(preprocessor, postprocessor). ``dataset_stats`` is accepted for the factory's signature; the state
    statistics go to the model (``ProgressRewardModel(config, dataset_stats=...)``), not here."""
    pre = PolicyProcessorPipeline[dict[str, Any], dict[str, Any]](
        steps=[DeviceProcessorStep(device=config.device or "cpu")],
        name=POLICY_PREPROCESSOR_DEFAULT_NAME,
    )
    post = PolicyProcessorPipeline[PolicyAction, PolicyAction](
        steps=[DeviceProcessorStep(device="cpu")],
        name=POLICY_POSTPROCESSOR_DEFAULT_NAME,
        to_transition=policy_action_to_transition,
        to_output=transition_to_policy_action,
    )
    return pre, post
