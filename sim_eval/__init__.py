"""Simulation: the evaluate stage and everything that needs a simulator, at the top of the packages.

- ``sim_eval.maniskill``: the embedded ManiSkill 3 scene family, scripted expert, behaviour mixes,
  dataset generation, banks of held-out states and the checkpoint evaluator of ``eval.kind=maniskill``.
- ``sim_eval.libero``: LIBERO-Long rollouts with LeRobot's environment, data collection, the
  ``eval.kind=libero`` evaluator and the sweep over runs.
- ``sim_eval.mismatch``: the semantic-mismatch benchmark of reward quality.
- Top-level modules: the pipeline below ``train.py`` (``pipeline``), the evaluate stage and its registry of
  evaluation kinds (``stage_evaluate``), the run-config checks of ``eval``
  (``run_config``), the data step of ``train.py`` (``dataset_build``), the vanilla baseline, the
  curation benchmark driver and report, aggregation of results over seeds, paired statistics.

The only package that imports simulators. May import ``ars`` and ``policy``; nothing imports it but
``train.py``.
"""
