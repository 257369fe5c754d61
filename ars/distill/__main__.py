"""``python -m ars.distill teacher=<run dir | progress table> [dataset=<root>] [labelled=1.0] out=<dir> ...``

Trains the causal progress model from any scorer's curves (ARS, privileged, GVL, TOPReward, external
tables), with a review store's corrections in force, and writes ``out/model`` (a LeRobot reward model,
type ``ars_progress``), ``summary.json``, ``loss.jsonl`` and ``loss.png``. ``resume=true`` continues an
interrupted run from its last checkpoint. Bad input exits 2 with one ``error:`` line naming the problem.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ars.common.cli_args import Arg, int_list, parse, parse_or_exit
from ars.common.errors import ArsError

USAGE = (
    "python -m ars.distill teacher=<run dir or progress table> [dataset=<lerobot root>] "
    "[labelled=1.0|0.2|0,3,7] [camera=KEY[,KEY]] [steps=2000] [seed=0] out=<dir> [review=<store>] "
    "[resume=true]"
)
SPEC = {
    "teacher": Arg(str, help="a scored run directory (curate/progress.parquet) or a progress table file"),
    "dataset": Arg(str, None, "the LeRobot dataset root a progress table scored (not for a run)"),
    "labelled": Arg(str, "1.0", "share in (0, 1] of the teacher's episodes, or an episode list 0,3,7"),
    "camera": Arg(str, None, "camera key(s), comma-separated (default: the teacher run's camera)"),
    "state": Arg(str, "observation.state", "the proprioception feature"),
    "steps": Arg(int, 2000, "optimizer steps in all"),
    "batch": Arg(int, 64, "frames per step"),
    "lr": Arg(float, 1e-3, "Adam learning rate"),
    "eval_every": Arg(int, 100, "steps between held-out evaluations"),
    "checkpoint_every": Arg(int, 500, "steps between checkpoints (a multiple of eval_every)"),
    "patience": Arg(int, 0, "evaluations without improvement before stopping (0: never stop early)"),
    "seed": Arg(int, 0, "seed of the labelled draw, the held-out split, initialisation and batches"),
    "shift": Arg(int, 4, "random-shift augmentation of the training frames, pixels at image_size (0: none)"),
    "weight_decay": Arg(float, 0.0, "AdamW weight decay (0: Adam)"),
    "image_size": Arg(int, 64, "frames are resized to this many pixels square"),
    "frame_stack": Arg(int, 4, "frames t-k+1..t each prediction reads"),
    "ensemble": Arg(int, 5, "heads of the ensemble (their spread is the uncertainty)"),
    "channels": Arg(str, "16,32,32", "channels of the CNN's stride-2 convolutions"),
    "width": Arg(int, 64, "feature width of a camera frame and of the state MLP"),
    "hidden": Arg(str, "128,128", "hidden widths of each head"),
    "out": Arg(str, help="output folder (a new or empty one, or this run's to resume)"),
    "review": Arg(
        str, None, "a review store: corrected curves replace the teacher's, excluded episodes drop"
    ),
    "resume": Arg(bool, False, "continue this run from its last checkpoint"),
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help") for a in argv):
        parse_or_exit(argv, SPEC, USAGE)  # prints the usage and every key, exits 0
    try:
        from ars.distill.distill_run import DistillRequest, ModelSettings, run
        from ars.distill.train import TrainSettings

        a = parse(argv, SPEC)
        request = DistillRequest(
            teacher=a["teacher"],
            out=Path(a["out"]),
            dataset=a["dataset"],
            labelled=a["labelled"],
            cameras=tuple(c.strip() for c in a["camera"].split(",") if c.strip()) if a["camera"] else (),
            state_key=a["state"],
            review=a["review"],
            resume=a["resume"],
            seed=a["seed"],
            model=ModelSettings(
                image_size=a["image_size"],
                frame_stack=a["frame_stack"],
                ensemble=a["ensemble"],
                conv_channels=tuple(int_list("channels", a["channels"], example="16,32")),
                width=a["width"],
                head_hidden=tuple(int_list("hidden", a["hidden"], example="128,128")),
            ),
            train=TrainSettings(
                steps=a["steps"],
                batch_size=a["batch"],
                lr=a["lr"],
                eval_every=a["eval_every"],
                checkpoint_every=a["checkpoint_every"],
                patience=a["patience"],
                seed=a["seed"],
                shift=a["shift"],
                weight_decay=a["weight_decay"],
            ),
        )
        summary = run(request)
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    h = summary["held_out"]
    corr = h["correlation_median"]
    print(
        f"trained {summary['steps']} steps (best at {summary['best_step']}) on "
        f"{summary['episodes']['train']} episodes; held-out ({summary['episodes']['held_out']}): "
        f"correlation median "
        f"{'n/a' if corr is None else f'{corr:.3f}'}, MAE {h['mae']:.4f}, 80 % coverage "
        f"{h['calibration']['coverage']:.2f}"
    )
    print(f"wrote {summary['model']} and {Path(summary['model']).parent / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
