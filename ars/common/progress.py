"""Progress bars for every long loop: their pacing and the one factory that applies it.

tqdm redraws on every update; in a terminal that is a live bar, but in a log file (CI, Slurm, Hydra's
joblib workers) it is one line per update. Long loops make their bar with :func:`progress_bar`, which
sets that pacing, so no loop can forget it.
"""

from __future__ import annotations

import sys
from typing import Any

TERMINAL_S = 0.1
LOG_S = 5.0  # a line every few seconds when stderr is not a terminal


def bar_interval() -> float:
    """Seconds between progress-bar refreshes: live in a terminal, every few seconds in a log."""
    return TERMINAL_S if sys.stderr.isatty() else LOG_S


def progress_bar(iterable: Any = None, **kwargs: Any) -> Any:
    """A tqdm bar (``tqdm.auto``) over ``iterable`` with ``kwargs``, refreshed at :func:`bar_interval`."""
    from tqdm.auto import tqdm

    return tqdm(iterable, mininterval=bar_interval(), **kwargs)
