"""ARS-Learn entry point: ``python train.py [stages=[curate]] [curation=privileged] [key=value ...]``.

The thin Hydra main of :mod:`sim_eval.pipeline` (also installed as the console command ``ars-train``):
it checks the whole config, builds the embedded dataset when the config asks for one, runs the stages
named in ``cfg.stages`` and writes ``report.json`` and ``report.md`` at the top of the run directory.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from ars.common.config import register
from sim_eval import pipeline
from sim_eval.pipeline import preflight, validate  # noqa: F401 - tests and notebooks call train.validate

register()


@hydra.main(version_base="1.3", config_path="configs", config_name="config")
def main(cfg: DictConfig) -> None:
    pipeline.hydra_job(cfg)


if __name__ == "__main__":
    main()
