"""TEST-ONLY: the train and evaluate stages with a reduced random π0.5 (tiny_pi05.py) on tiny fixture data.

    HF_HOME=<cache with the tiny tokenizer> HF_HUB_OFFLINE=1 python tests/policy/pi05_chain_smoke.py OUT
Prints one JSON line with the stage summaries.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).parent
# The repository before tests/: tests/ars/<name>/ folders would otherwise shadow ars.<name> packages.
sys.path[:0] = [str(HERE), str(HERE.parents[1])]
sys.path.append(str(HERE.parent))

from factories import TASK_A, TASK_B, compose_config, datasets_override, make_dataset  # noqa: E402
from tiny_pi05 import tiny_pi05_sizes  # noqa: E402


def main(out: Path) -> None:
    from omegaconf import OmegaConf

    from ars.scoring import stage_curate
    from policy import stage_train
    from sim_eval import stage_evaluate
    from sim_eval.pipeline import validate

    demos = make_dataset(out / "demos", [dict(n=14, task=TASK_A)], repo_id="test/demos")
    rolls = make_dataset(
        out / "rolls", [dict(n=14, task=TASK_B), dict(n=12, task=TASK_A, success=False)], repo_id="test/rolls"
    )
    cfg = compose_config(
        [
            "dataset=lerobot",
            datasets_override(demos, rolls, rollout_repo="test/rolls", names=("d", "r")),
            "dataset.build.image_size=32",
            f"paths.data_dir={out / 'data'}",
            f"run_dir={out / 'run'}",
            "progress_bars=false",
            "curation.horizon=4",
            "policy=pi05",
            "policy.params.pretrained=null",
            "policy.params.dtype=float32",
            "policy.params.gradient_checkpointing=false",
            "+policy.params.image_resolution=[28,28]",
            "+policy.params.tokenizer_max_length=48",
            "+policy.params.num_inference_steps=2",
            "train.steps=2",
            "train.save_every=1",
            "train.batch_size=2",
            "eval.n_episodes=1",
            "eval.max_steps=3",
            "eval.n_videos=0",
        ]
    )
    OmegaConf.set_struct(cfg, False)
    validate(cfg)
    run = out / "run"
    with tiny_pi05_sizes():
        stage_curate.run(cfg, run)
        train = stage_train.run(cfg, run)
        cfg.train.steps = 3
        resumed = stage_train.run(cfg, run)
        evaluate = stage_evaluate.run(cfg, run)
        # fine-tune from the saved checkpoint as a local pretrained folder (the policy=pi05 loading path)
        cfg.policy.params.pretrained = str(run / "train" / "checkpoints" / "000003" / "pretrained_model")
        cfg.curate.from_run, cfg.train.steps = str(run), 1
        finetuned = stage_train.run(cfg, out / "run2")
    print(
        json.dumps(
            {
                "train": {k: train[k] for k in ("steps", "checkpoints", "final_loss")},
                "resumed": {k: resumed[k] for k in ("steps", "resumed_from", "samples_drawn_this_run")},
                "evaluate": [{k: c[k] for k in ("step", "episodes")} for c in evaluate["checkpoints"]],
                "finetuned_from_local": finetuned["steps"],
            }
        )
    )


if __name__ == "__main__":
    main(Path(sys.argv[1]))
