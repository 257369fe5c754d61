"""Policy learning on curated chunks: pools, stratified sampler, LeRobot policies, training loop.

The train stage (``policy.stage_train``) reads ``<run>/curate/selection.parquet`` and the datasets and
writes LeRobot checkpoints; ``policy.run_config`` checks its part of a run config. May import ``ars``
(``ars.common`` and the curves of ``ars.data``); never ``sim_eval``.
"""
