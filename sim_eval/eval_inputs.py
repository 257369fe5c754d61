"""The typed inputs of the evaluate stage (:class:`EvalInputs`), shared by every evaluation kind."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ars.common.config import CurateRef, DatasetCfg, EvalCfg, PolicyCfg, RayCfg, TrainCfg
from ars.common.stage_inputs import StageInputs


@dataclass(frozen=True)
class EvalInputs(StageInputs):
    """What the evaluate stage reads: its group (``eval``), the policy it loads (``policy``: state keys,
    name and params recorded with results), the scene's image size and data manifest (``dataset.build``),
    the training budget recorded with results (``train.steps``, ``train.batch_size``), where the
    checkpoints are (``curate.from_run`` with ``eval.from_run``), the cluster of ``eval.executor=ray``
    (``ray``), and named shared keys: ``horizon`` (H, ``curation.horizon``: the chunk the policy was
    trained on), ``method`` (``curation.name``: the results' folder), ``seed``, ``progress_bars``."""

    eval: EvalCfg
    policy: PolicyCfg
    dataset: DatasetCfg
    train: TrainCfg
    curate: CurateRef
    ray: RayCfg
    horizon: int
    method: str
    seed: int
    progress_bars: bool

    @classmethod
    def of(cls, cfg: Any) -> EvalInputs:
        return cls(
            cfg.eval,
            cfg.policy,
            cfg.dataset,
            cfg.train,
            cfg.curate,
            cfg.ray,
            int(cfg.curation.horizon),
            str(cfg.curation.name),
            int(cfg.seed),
            bool(cfg.progress_bars),
        )
