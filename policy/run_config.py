"""The policy and training parts of a run config, checked beyond their types (the train stage's inputs).

``validate`` raises :class:`~ars.common.config.ConfigError` naming the key and what is accepted.
"""

from __future__ import annotations

from typing import Any

from ars.common.config import ConfigError, check_choice


def validate(cfg: Any) -> None:
    """Check ``cfg.policy``, ``cfg.train`` and where the chunks come from; ConfigError names the key."""
    from policy.build import POLICIES
    from policy.env_state import EnvStateError, parse

    check_choice("policy.name", cfg.policy.name, tuple(sorted(POLICIES)))
    check_choice("policy.inputs", cfg.policy.inputs, ("state", "image"))
    try:
        parse(list(cfg.policy.env_state_keys))
    except EnvStateError as e:
        raise ConfigError(str(e)) from None
    if cfg.policy.inputs == "image":
        _check_cameras(cfg)
    t = cfg.train
    from policy.trainer import TrainSettings

    try:  # train.steps, batch_size, save_every: checked once, by TrainSettings
        TrainSettings(t.steps, t.batch_size, t.save_every)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    if t.mixed_precision is not None:
        check_choice("train.mixed_precision", t.mixed_precision, ("no", "bf16", "fp16"))
    for key, ratio in (("train.ratio", t.ratio), ("curation.train_ratio", cfg.curation.train_ratio)):
        for pool, w in (ratio or {}).items():
            check_choice(f"{key} key", pool, ("demo", "rollout"))
            if w < 0:
                raise ConfigError(f"{key}.{pool} must be >= 0, got {w}")
    if "curate" not in cfg.stages and not cfg.curate.from_run:
        raise ConfigError("stages without curate need curate.from_run=PATH (an earlier run directory)")


def _check_cameras(cfg: Any) -> None:
    """``policy.cameras`` is well formed, and a policy that reads one camera is not given a list of several
    (``all`` is resolved against the data later, by the feature check and the train stage)."""
    from policy.build import PolicyConfigError, camera_args
    from policy.image_chunks import ALL, check_setting, resolve_cameras

    setting = cfg.policy.get("cameras")
    try:
        check_setting(setting)
        if setting != ALL:
            camera_args(cfg.policy.name, resolve_cameras(setting, cfg.dataset.camera, {}))
    except PolicyConfigError as e:
        raise ConfigError(str(e)) from None
