"""``python -m sim_eval.acceptance [out=outputs/acceptance] [steps=environment,vlm,policy,evaluation]
[cpu=false] [episodes=2] [train_steps=20] [rollouts=2] [min_free_gb=20]
[usd_per_mtok_prompt=0 usd_per_mtok_completion=0] [HYDRA_OVERRIDE ...]``

Runs every real part of the project once against the configured setup, e.g.::

    python -m sim_eval.acceptance curation=ars_ref vlm=qwen36_27b_vllm vlm.base_url=http://gpu01:8000/v1 \\
        dataset=libero_long policy=pi05 policy.params.pretrained=/ckpt/pi05_base eval.kind=libero

and prints a pass / fail / skip table with the figures and the change to make for every failure; the same
goes to ``<out>/acceptance.json``. Nothing is downloaded; a missing piece is a named failure or skip.
Exit status: 0 when nothing failed (skips allowed), 1 when a step failed, 2 on bad arguments.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common.cli_args import Arg, ArgError, parse, split_own

OWN = {
    "out": Arg(str, "outputs/acceptance", "where acceptance.json and the short runs go"),
    "steps": Arg(str, "environment,vlm,policy,evaluation", "the groups of steps to run"),
    "cpu": Arg(bool, False, "also fine-tune without a GPU (slow for the full pi0.5)"),
    "episodes": Arg(int, 2, "episodes ARS scores"),
    "train_steps": Arg(int, 20, "fine-tuning steps"),
    "rollouts": Arg(int, 2, "evaluation rollouts"),
    "min_free_gb": Arg(float, 20.0, "free disk the data and output folders need"),
    "usd_per_mtok_prompt": Arg(float, 0.0, "the endpoint's price per million prompt tokens (cost estimate)"),
    "usd_per_mtok_completion": Arg(float, 0.0, "... and per million completion tokens"),
}


def run(cfg, settings, groups: list[str], echo=print) -> list:
    """The steps of ``groups`` in order, each as a ``report.Step``."""
    from sim_eval.acceptance import steps
    from sim_eval.acceptance.report import timed

    state = steps.State()
    done = []
    for name, fn in steps.STEPS:
        if name.split(":")[0].lower() not in groups:
            continue
        echo(f"acceptance: {name} ...", flush=True)
        step = timed(name, lambda fn=fn: fn(cfg, settings, state), steps.explain)
        echo(f"acceptance: {name}: {step.status.upper()} ({step.seconds:.1f} s)", flush=True)
        done.append(step)
    return done


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    from sim_eval.acceptance import report, steps

    own, overrides = split_own(argv, tuple(OWN))
    try:
        a = parse([f"{k}={v}" for k, v in own.items()], OWN)
        groups = [g.strip().lower() for g in a["steps"].split(",") if g.strip()]
        unknown = sorted(set(groups) - set(steps.GROUPS))
        if unknown or not groups:
            raise ArgError(f"steps: unknown {unknown or groups}; choose from {', '.join(steps.GROUPS)}")
        for k in ("episodes", "train_steps", "rollouts"):
            if a[k] < 1:
                raise ArgError(f"{k}={a[k]}: must be >= 1")
    except ArgError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    import os

    for var in ("HF_HUB_OFFLINE", "TRANSFORMERS_OFFLINE"):  # nothing is downloaded: what is missing is named
        os.environ.setdefault(var, "1")
    from hydra.errors import HydraException
    from omegaconf import OmegaConf

    from ars.common.config import compose
    from ars.common.errors import ArsError

    out = Path(a["out"]).resolve()
    try:
        cfg = compose([*overrides, f"run_dir={out / 'run'}", "progress_bars=false"])
        OmegaConf.set_struct(cfg, False)
        from sim_eval.pipeline import validate

        validate(cfg)
    except (HydraException, ArsError) as e:
        print(f"error: {e} (other keys are train.py overrides)", file=sys.stderr)
        return 2
    settings = steps.Settings(
        out,
        a["episodes"],
        a["train_steps"],
        a["rollouts"],
        a["cpu"],
        a["min_free_gb"],
        a["usd_per_mtok_prompt"],
        a["usd_per_mtok_completion"],
    )
    done = run(cfg, settings, groups)
    path = report.write(done, out)
    print("\n" + report.table(done))
    print(f"\nwrote {path}")
    return 1 if any(s.status == "fail" for s in done) else 0


if __name__ == "__main__":
    sys.exit(main())
