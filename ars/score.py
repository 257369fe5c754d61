"""Score every episode of the configured datasets with one scorer, without training:

    python -m ars.score curation=ars vlm=qwen36_27b_vllm [out=DIR] [dry_run=true] [other overrides]

Takes the same Hydra overrides as ``train.py``; runs the curate stage's scoring and writes under ``out``
(default ``outputs/score/<curation>``): per-episode results in the score cache (one JSON each, atomic,
resumable, leased so several processes or machines can run this on one dataset at once),
``curate/progress.parquet`` (``episode_index, frame_index, progress``, + ``points``), ``scores.jsonl``,
``summary.json`` with the completion rate and per-agent usage, and per-episode timeline views.
Selection uses the preset's rule; ``curation.rule=none`` scores only. ``dry_run=true`` prints the token
estimate of an ARS run against a real endpoint and exits before any request. The data must exist: embedded
data that is missing (or built with other settings) stops with the command that generates it.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common.errors import ArsError


def main(argv: list[str] | None = None) -> int:
    from hydra.errors import HydraException
    from omegaconf import OmegaConf

    from ars.common.cli_args import Arg, split_parse
    from ars.common.config import REPO_ROOT, compose
    from ars.scoring import run_config, stage_curate
    from ars.scoring.dry_run import estimate

    own_spec = {"out": Arg(str, ""), "dry_run": Arg(bool, False)}
    try:
        own, overrides = split_parse(list(sys.argv[1:] if argv is None else argv), own_spec)
        cfg = compose(["stages=[curate]", *overrides])
    except (ArsError, HydraException) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = Path(own.get("out") or REPO_ROOT / "outputs" / "score" / cfg.curation.name)
    OmegaConf.set_struct(cfg, False)
    cfg.run_dir = str(out)
    try:
        run_config.validate(cfg)
        if own["dry_run"]:
            if cfg.curation.scorer.name != "ars" or (cfg.vlm or {}).get("name") == "sim_oracle":
                print(
                    "dry run: the token estimate covers ARS against a real endpoint only; "
                    f"nothing to estimate for scorer {cfg.curation.scorer.name!r} here"
                )
            else:
                print(estimate(cfg))
            return 0
        result = stage_curate.run(cfg, out)
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    usage = result.get("ars_usage") or {}
    rate = usage.get("completion_rate")
    print(f"scored -> {out / 'curate' / 'progress.parquet'}")
    if rate is not None:
        print(f"completion {usage['completed']}/{usage['n_trajectories']} ({100 * rate:.2f}%)")
    print(f"failed episodes: {result['n_failed_episodes']}; summary: {out / 'curate' / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
