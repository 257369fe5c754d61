"""Simulation: the pipeline below ``train.py``, the evaluate stage and everything that needs a simulator.

- ``sim_eval.maniskill``: the embedded ManiSkill 3 scene family, scripted expert, behaviour mixes, banks
  of held-out states and the checkpoint evaluator of ``eval.kind=maniskill``.
- ``sim_eval.libero``: LIBERO-Long rollouts with LeRobot's environment, the ``eval.kind=libero``
  evaluator and the sweep over runs.
- ``sim_eval.mismatch``: the semantic-mismatch benchmark of reward quality.
- ``sim_eval.datagen``: data generation, apart from evaluation (the embedded scene's datasets and banks,
  rendering on demand, LIBERO collection, the mismatch samples, the data step of ``train.py``).
- Top-level modules: the pipeline (``pipeline``: validate, preflight, data step, stages, report), the
  evaluate stage and its registry of evaluation kinds (``stage_evaluate``, ``eval_inputs``), the
  run-config checks of ``eval`` (``run_config``), the vanilla baseline, the curation benchmark driver and
  report, aggregation of results over seeds, paired statistics.

The only package that imports simulators. May import ``ars`` and ``policy``; inside it the evaluators
never import ``sim_eval.datagen`` (``tests/test_layers.py``); nothing imports it but ``train.py``.
"""
