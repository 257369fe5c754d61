"""Data generation, apart from evaluation: every dataset the project makes itself.

- ``benchmark_data``: the embedded scene's mixed-quality rollouts, expert episodes and the banks of
  held-out states (``make demo``, ``make benchmark``; ``ars-make-data``).
- ``demo_data``: the rendered ``maniskill_demo`` dataset; ``frames_on_demand``: rendering the camera of an
  unrendered dataset when a scorer needs it (once, cached).
- ``lerobot_writer``, ``dataset_writer``: recorded episodes -> LeRobotDataset v3 (LeRobot's own writer).
- ``dataset_build``: the data step of ``train.py`` (builds what ``dataset.build`` names).
- ``libero_collect``: LIBERO rollouts recorded as a dataset; ``mismatch_data``: the samples of the
  semantic-mismatch benchmark.
- ``cli_args``: the generators' shared argument checks.

May import ``ars``, ``policy`` and the rest of ``sim_eval`` (the scenes, experts and banks it records);
the evaluators never import it (``tests/test_layers.py``), and only ``sim_eval.pipeline``,
``sim_eval.benchmark`` and ``sim_eval.acceptance`` above it do.
"""
