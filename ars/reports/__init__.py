"""Reports: what a person looks at after scoring or a run.

- :mod:`ars.reports.plots`: progress curves with the kept chunk starts marked.
- :mod:`ars.reports.episode_views`: a scored episode's timeline PNG (``fig:ars-timeline`` style) and
  Rerun recording.
- :mod:`ars.reports.usage_summary`: completion rate and per-agent queries and tokens
  (``tab:ars-agent-usage``).
- :mod:`ars.reports.run_report`: ``report.json`` / ``report.md`` at the top of a run directory.

May import ``ars.common``, ``ars.data`` and the pure packages; no scoring happens here.
"""
