"""Progress-bar pacing shared by every long loop (pure).

tqdm redraws on every update; in a terminal that is a live bar, but in a log file (CI, Slurm, Hydra's
joblib workers) it is one line per update. Long loops pass ``mininterval=bar_interval()``.
"""

from __future__ import annotations

import sys

TERMINAL_S = 0.1
LOG_S = 5.0  # a line every few seconds when stderr is not a terminal


def bar_interval() -> float:
    """Seconds between progress-bar refreshes: live in a terminal, every few seconds in a log."""
    return TERMINAL_S if sys.stderr.isatty() else LOG_S
