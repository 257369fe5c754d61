"""A session-wide curated run for the review tests (see ``review_run.py``)."""

from __future__ import annotations

import pytest
from review_run import curate


@pytest.fixture(scope="session")
def curated(tiny_data, tmp_path_factory):
    """(config, curate result, run dir) of a session-wide curated run. Read-only."""
    root = tmp_path_factory.mktemp("review_run")
    cfg, result = curate(tiny_data, root)
    return cfg, result, root / "run"
