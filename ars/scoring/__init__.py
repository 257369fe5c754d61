"""Batch scoring and the curate stage: many episodes through one scorer, resumably, then selection.

- :mod:`ars.scoring.batch`: concurrent scoring of episodes, each written to the cache as it finishes.
- :mod:`ars.scoring.leases`: per-episode leases so several processes or machines share one dataset.
- :mod:`ars.scoring.score_cache`: one file per episode keyed on the scorer's provenance and the data.
- :mod:`ars.scoring.run_config`: the dataset and curation parts of a run config: checks, catalog,
  scorer parameters, rule.
- :mod:`ars.scoring.stage_curate`: the curate stage (reads the dataset, writes ``<run>/curate/``).
- :mod:`ars.scoring.dry_run`, :mod:`ars.scoring.show_episode`: the logic behind ``python -m ars.score
  dry_run=true`` and ``python -m ars.show_episode``.

The top of ``ars``: may import every other ``ars`` subpackage, nothing outside ``ars``.
"""
