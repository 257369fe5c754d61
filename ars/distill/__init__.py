"""A small causal progress model that reads only what a real robot records, packaged as a LeRobot reward
model (issue 28, part 1), and its online API.

What lives here:

- ``configuration_progress``: :class:`ProgressConfig` (alias ``ProgressModelConfig``), registered with
  LeRobot as the reward-model type ``ars_progress``; it refuses ``privileged.*`` inputs.
- ``modeling_progress``: :class:`~ars.distill.modeling_progress.ProgressRewardModel`, a per-frame CNN
  (shared across cameras) + state MLP + task embedding over a causal frame stack, feeding an ensemble of
  heads: progress in [0, 1] per frame (mean of the heads) and an uncertainty (their spread).
- ``processor_progress``: the pre/post processors LeRobot's factory looks up by type name.
- ``online``: :class:`~ars.distill.online.ProgressModel`, ``reset(task)`` / ``step(frames, state)`` for a
  control loop, equal to scoring the whole episode at once.
- ``errors``: the named errors of this package.

Importing ``ars.distill`` registers ``ars_progress`` with LeRobot, so
``lerobot.rewards.factory.get_reward_model_class("ars_progress")`` and ``make_reward_model_config`` find
it. This package imports torch and lerobot; it may import ``ars.common``, ``ars.data`` and
``ars.metrics`` only, and ``ars/__init__.py`` does not import it (``import ars`` stays light).
"""

from __future__ import annotations

from ars.distill.configuration_progress import ProgressConfig, ProgressModelConfig
from ars.distill.modeling_progress import ProgressRewardModel
from ars.distill.online import ProgressModel

__all__ = ["ProgressConfig", "ProgressModel", "ProgressModelConfig", "ProgressRewardModel"]
