"""Reviewing a run's progress curves in a browser, and feeding the decisions back into curation.

``python -m ars.review run=<run dir>`` serves the review pages (``app.py``) over the run's files
(``run_data.py``); decisions go into an append-only SQLite store (``ars.curation.review_store``, with the
corrections' rules in ``ars.curation.corrections``); ``python train.py curation=<preset>
curation.review=<store>`` overlays them on the cached scores (``ars.scoring.review_overlay``).
"""
