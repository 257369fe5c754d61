"""The typed inputs of the curate stage (:class:`CurateInputs`), read by the stage and its helpers
(``ars.scoring.run_config``, the executors) instead of the whole config."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ars.common.config import CurationCfg, DatasetCfg, PathsCfg, RayCfg
from ars.common.stage_inputs import StageInputs


@dataclass(frozen=True)
class CurateInputs(StageInputs):
    """What the curate stage reads: its group (``curation``), the episodes it scores (``dataset``), the
    score cache (``paths``), the endpoint of the VLM scorers (``vlm``: the top-level group, or None), the
    cluster of ``curation.executor=ray`` (``ray``), the run's ``seed`` (random_keep's default seed) and
    ``progress_bars``."""

    curation: CurationCfg
    dataset: DatasetCfg
    paths: PathsCfg
    vlm: Any
    ray: RayCfg
    seed: int
    progress_bars: bool

    @classmethod
    def of(cls, cfg: Any) -> CurateInputs:
        return cls(
            cfg.curation,
            cfg.dataset,
            cfg.paths,
            cfg.get("vlm"),
            cfg.ray,
            int(cfg.seed),
            bool(cfg.progress_bars),
        )
