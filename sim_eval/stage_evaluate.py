"""The evaluate stage on the embedded default: roll out every checkpoint in the ManiSkill demo scene
(``eval.kind=libero`` hands over to :mod:`sim_eval.libero.stage`).

Writes under ``<run_dir>/evaluate/``: ``results/<step>.json`` per checkpoint as it finishes (a rerun
skips finished checkpoints), ``videos/<step>_ep<i>.mp4`` for the first few episodes, ``results.csv``,
``success.png`` (success vs step) and ``summary.json`` with the best checkpoint.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ars import atomic
from sim_eval.checkpoint_results import best_checkpoint, summarize


def checkpoints_dir(cfg: Any, run_dir: Path) -> Path:
    src = Path(cfg.eval.from_run) if cfg.eval.from_run else Path(run_dir)
    d = src / "train" / "checkpoints"
    if not d.is_dir() or not any(p.is_dir() for p in d.iterdir()):
        raise FileNotFoundError(
            f"no checkpoints in {d}; run the train stage first or set eval.from_run=<run dir>"
        )
    return d


def run(cfg: Any, run_dir: Path) -> dict[str, Any]:
    if cfg.eval.kind == "libero":
        from sim_eval.libero import stage

        return stage.run(cfg, run_dir)
    from tqdm.auto import tqdm

    from sim_eval.maniskill.features import FPS
    from sim_eval.maniskill.policy_rollout import eval_seed, load_policy, run_episode
    from sim_eval.maniskill.scene import make_env

    e = cfg.eval
    out = Path(run_dir) / "evaluate"
    ckpts = sorted(p for p in checkpoints_dir(cfg, run_dir).iterdir() if p.is_dir() and p.name.isdigit())
    if e.checkpoints == "last":
        ckpts = ckpts[-1:]
    env = None
    results = []
    bar = tqdm(total=len(ckpts) * e.n_episodes, desc="evaluating", unit="ep", disable=not cfg.progress_bars)
    for ckpt in ckpts:
        step = int(ckpt.name)
        path = out / "results" / f"{ckpt.name}.json"
        if path.is_file():
            results.append(json.loads(path.read_text()))
            bar.update(e.n_episodes)
            continue
        if env is None:
            env = make_env(cfg.dataset.build.image_size)
        policy, pre, post = load_policy(ckpt / "pretrained_model")
        episodes = []
        for i in range(e.n_episodes):
            seed = eval_seed(e.seed, i)
            video = out / "videos" / f"{ckpt.name}_ep{i}.mp4" if i < e.n_videos else None
            ok, steps = run_episode(
                env,
                policy,
                pre,
                post,
                seed,
                cfg.policy.state_key,
                list(cfg.policy.env_state_keys),
                e.max_steps,
                video,
                FPS,
            )
            episodes.append(
                {
                    "index": i,
                    "seed": seed,
                    "success": ok,
                    "steps": steps,
                    "video": str(video) if video else None,
                }
            )
            bar.update(1)
            bar.set_postfix(step=step, ok=sum(x["success"] for x in episodes))
        result = {**summarize(episodes, step), "checkpoint": str(ckpt), "episodes_detail": episodes}
        atomic.write_json(path, result)
        results.append(result)
    bar.close()
    if env is not None:
        env.close()
    results.sort(key=lambda r: r["step"])
    best = best_checkpoint(results)
    import pandas as pd

    table = pd.DataFrame(
        [{k: r[k] for k in ("step", "episodes", "successes", "success_rate")} for r in results]
    )
    atomic.write_text(out / "results.csv", table.to_csv(index=False))
    plot = _plot(table, out / "success.png")
    summary = {
        "checkpoints": [
            {k: r[k] for k in ("step", "episodes", "successes", "success_rate")} for r in results
        ],
        "best": {k: best[k] for k in ("step", "success_rate", "checkpoint")} if best else None,
        "n_episodes": e.n_episodes,
        "max_steps": e.max_steps,
        "seed": e.seed,
        "videos": sorted(str(p) for p in (out / "videos").glob("*.mp4")) if (out / "videos").is_dir() else [],
        "plot": plot,
    }
    atomic.write_json(out / "summary.json", summary)
    return {**summary, "markdown": _markdown(summary, out)}


def _plot(table: Any, path: Path) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3))
    ax.plot(table["step"], table["success_rate"], marker="o")
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("training step")
    ax.set_ylabel("success rate")
    ax.set_title("ManiSkill demo scene: success per checkpoint", fontsize=10)
    fig.tight_layout()
    atomic.write_bytes_with(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return str(path)


def _markdown(s: dict[str, Any], out: Path) -> str:
    lines = [
        f"{s['n_episodes']} episodes per checkpoint (evaluation seed {s['seed']}, at most {s['max_steps']} "
        "control steps).",
        "",
        "| step | episodes | successes | success rate |",
        "|---|---|---|---|",
    ]
    for r in s["checkpoints"]:
        lines.append(f"| {r['step']} | {r['episodes']} | {r['successes']} | {r['success_rate']:.2f} |")
    if s["best"]:
        lines += [
            "",
            f"**Best checkpoint: step {s['best']['step']}, success {s['best']['success_rate']:.2f}** "
            "(ties: earliest step)",
        ]
    lines += ["", f"![success per checkpoint]({Path(s['plot']).relative_to(out.parent)})"]
    if s["videos"]:
        lines += [
            "",
            "Videos: "
            + ", ".join(f"[{Path(v).name}]({Path(v).relative_to(out.parent)})" for v in s["videos"]),
        ]
    return "\n".join(lines)
