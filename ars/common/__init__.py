"""Project-wide utilities: the one place every package (``ars``, ``policy``, ``sim_eval``,
``real_robot``, ``train.py``) may import.

- :mod:`ars.common.config`: the typed schema of the Hydra config tree, composing it in-process, the checks
  every run shares and :class:`~ars.common.config.ConfigError`.
- :mod:`ars.common.cli_args`: ``key=value`` command-line arguments with named errors.
- :mod:`ars.common.atomic`: atomic file writes (a crash never leaves half a file).
- :mod:`ars.common.progress`: ``progress_bar``, the one progress-bar factory (a live bar in a terminal,
  a line every few seconds in a log).

Imports nothing else of the project and neither torch nor lerobot (a test checks it).
"""
