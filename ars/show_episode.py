"""Views of any scored episode: ``python -m ars.show_episode episode=N [out=DIR] [overrides as for train.py]``

Reads the episode's score from the score cache (the same overrides that scored it, e.g.
``curation=ars vlm=qwen36_27b_vllm``; nothing is scored here) and writes ``ep<N>.png`` (progress curve,
frame insets, event intervals) and ``ep<N>.rrd`` (open with ``rerun ep<N>.rrd``). ``episode`` is the
global episode index of the configured datasets.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common.errors import ArsError


def main(argv: list[str] | None = None) -> int:
    from hydra.errors import HydraException

    from ars.common.cli_args import split_own
    from ars.common.config import compose
    from ars.scoring import run_config
    from ars.scoring.show_episode import show_episode

    own, overrides = split_own(list(sys.argv[1:] if argv is None else argv), ("episode", "out"))
    if not own.get("episode", "").isdigit():
        print("error: give episode=N (a global episode index)", file=sys.stderr)
        return 2
    try:
        cfg = compose(["stages=[curate]", "run_dir=.", *overrides])
        run_config.validate(cfg)
        paths = show_episode(cfg, int(own["episode"]), Path(own.get("out") or "."))
    except (HydraException, ArsError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
