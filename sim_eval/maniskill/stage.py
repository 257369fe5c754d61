"""The evaluate stage with ``eval.kind=maniskill`` (the embedded default): roll out every checkpoint in the
ManiSkill scene, on seeded initial states or a stored bank (``eval.bank``).

Writes under ``<run_dir>/evaluate/``: ``results/<step>.json`` per checkpoint as it finishes (a rerun
skips finished checkpoints), ``videos/<step>_ep<i>.mp4`` for the first few episodes, ``results.csv``,
``success.png`` (success vs step) and ``summary.json`` with the best checkpoint.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ars.common import atomic
from ars.common.progress import progress_bar
from sim_eval.checkpoint_results import best_checkpoint, summarize
from sim_eval.eval_inputs import EvalInputs
from sim_eval.run_files import checkpoints_dir, curated_dir, retained_ratio


@dataclass
class _Pending:
    """A checkpoint still to evaluate (or to finish: some of its episodes may have their files)."""

    ckpt: Path
    step: int
    path: Path  # results/<step>.json
    layout: Path | None  # the aggregate layout's step_<n>.json, when eval.results is set
    folder: Path  # episodes/<step>_<key>/: one file per finished episode
    videos: dict[int, Path]

    @property
    def key(self) -> str:
        return f"step {self.step}"


def run(cfg: EvalInputs, run_dir: Path) -> dict[str, Any]:
    from sim_eval.maniskill.checkpoint_eval import (
        check_results_folder,
        collect_episodes,
        layout_result,
        write_result,
    )

    e = cfg.eval
    out = Path(run_dir) / "evaluate"
    ckpts = sorted(p for p in checkpoints_dir(cfg, run_dir).iterdir() if p.is_dir() and p.name.isdigit())
    if e.checkpoints == "last":
        ckpts = ckpts[-1:]
    states, bank = eval_states(cfg)
    settings = result_settings(cfg, bank)
    key = _states_key(settings)
    extra = {
        "retained": retained_ratio(curated_dir(cfg, run_dir)),
        "bank": bank.name if bank else None,
        "run_dir": str(run_dir),
    }
    results = []
    pending: list[_Pending] = []
    total = len(ckpts) * len(states)
    bar = progress_bar(total=total, desc="evaluating", unit="ep", disable=not cfg.progress_bars)
    for ckpt in ckpts:
        step = int(ckpt.name)
        path = out / "results" / f"{ckpt.name}.json"
        layout = _layout_path(cfg, step)
        # A finished checkpoint is reused only when it was evaluated on the same states and step cap.
        old = json.loads(path.read_text()) if path.is_file() else None
        same = old is not None and _states_key(old.get("settings")) == key
        if same and (layout is None or check_results_folder(layout, settings)):
            results.append(old)
            bar.update(len(states))
            continue
        videos = {i: out / "videos" / f"{ckpt.name}_ep{i}.mp4" for i, _ in states[: e.n_videos]}
        folder = out / "episodes" / f"{ckpt.name}_{key}"
        bar.update(len(_done(folder, states)))
        pending.append(_Pending(ckpt, step, path, layout, folder, videos))

    def finish(p: _Pending, timing: dict) -> None:
        """Write the result of ``p`` from its episode files (every state has one)."""
        episodes = collect_episodes(p.folder, states)
        detail = [{**ep, "index": k} for k, ep in enumerate(episodes)]
        result = {
            **summarize(detail, p.step),
            "checkpoint": str(p.ckpt),
            "episodes_detail": detail,
            "timing": timing,
            "settings": settings,
        }
        atomic.write_json(p.path, result)
        if p.layout is not None:
            check_results_folder(p.layout, settings)
            method = cfg.method
            write_result(
                p.layout,
                layout_result(method, cfg.seed, p.step, episodes, settings, {**extra, "timing": timing}),
            )
        results.append(result)

    if e.executor == "ray":
        errors = _evaluate_blocks(cfg, pending, states, bar, finish, workers=None)
    elif e.workers > 1 and len(pending) * len(states) > e.block:
        errors = _evaluate_blocks(cfg, pending, states, bar, finish, workers=e.workers)
    else:
        errors = _evaluate_local(cfg, pending, states, bar, finish)
    bar.close()
    if errors:
        from sim_eval.maniskill.ray_eval import failed

        raise failed(errors, len(ckpts))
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
        "n_episodes": len(states),
        "bank": {"name": bank.name, "hash": bank.hash, "states": len(bank)} if bank else None,
        "max_steps": e.max_steps,
        "seed": e.seed,
        "videos": sorted(str(p) for p in (out / "videos").glob("*.mp4")) if (out / "videos").is_dir() else [],
        "plot": plot,
    }
    atomic.write_json(out / "summary.json", summary)
    return {**summary, "markdown": _markdown(summary, out)}


def _evaluate_local(
    cfg: EvalInputs, pending: list[_Pending], states: list[tuple[int, int]], bar: Any, finish: Callable
) -> dict[str, str]:
    """Evaluate ``pending`` one after the other in one scene of this process, ``finish(pending, timing)``
    as each ends; no failures to return (an error is raised)."""
    from sim_eval.maniskill.checkpoint_eval import LoadedPolicy, no_timing, run_states
    from sim_eval.maniskill.features import FPS

    env = None
    try:
        for p in pending:
            if len(_done(p.folder, states)) == len(states):
                finish(p, no_timing())
                continue
            if env is None:
                from sim_eval.maniskill.scene import make_env

                env = make_env(cfg.dataset.build.image_size)
            ok = [0]

            def tick(ep: dict, ok: list = ok, step: int = p.step) -> None:
                ok[0] += ep["success"]
                bar.update(1)
                bar.set_postfix(step=step, ok=ok[0], refresh=False)

            timing = run_states(
                env,
                LoadedPolicy.load(p.ckpt / "pretrained_model"),
                states,
                p.folder,
                cfg.policy.state_key,
                list(cfg.policy.env_state_keys),
                cfg.eval.max_steps,
                p.videos,
                FPS,
                tick,
            )
            finish(p, timing)
    finally:
        if env is not None:
            env.close()
    return {}


def _evaluate_blocks(
    cfg: EvalInputs,
    pending: list[_Pending],
    states: list[tuple[int, int]],
    bar: Any,
    finish: Callable,
    workers: int | None,
) -> dict[str, str]:
    """Evaluate ``pending`` in blocks of ``eval.block`` states of every checkpoint in flight at once: on
    Ray actors (``workers`` None) or in ``workers`` local processes; ``finish(pending, timing)`` as each
    checkpoint's last block is in (timing in worker seconds); returns the first failure of each failed
    checkpoint, by ``_Pending.key``."""
    from sim_eval.maniskill.checkpoint_eval import no_timing
    from sim_eval.maniskill.features import FPS
    from sim_eval.maniskill.ray_eval import blocks_of

    blocks = []
    for p in pending:
        done = _done(p.folder, states)
        todo = [(i, s) for i, s in states if i not in done]
        if not todo:
            finish(p, no_timing())
            continue
        blocks += blocks_of(
            p.key,
            todo,
            cfg.eval.block,
            pretrained=str(p.ckpt / "pretrained_model"),
            folder=str(p.folder),
            image_size=int(cfg.dataset.build.image_size),
            state_key=cfg.policy.state_key,
            env_state_keys=tuple(cfg.policy.env_state_keys),
            max_steps=int(cfg.eval.max_steps),
            videos=tuple((i, str(v)) for i, v in p.videos.items()),
            fps=FPS,
        )
    if not blocks:
        return {}
    by_key = {p.key: p for p in pending}

    def tick(answer: dict) -> None:
        if "timing" in answer:
            bar.update(answer["n"])

    def done_with(key: str, timing: dict) -> None:
        finish(by_key[key], timing)

    if workers is None:
        from sim_eval.maniskill.ray_eval import evaluate_all

        return evaluate_all(cfg.ray, blocks, tick, done_with)
    from sim_eval.maniskill.process_eval import evaluate_in_processes

    return evaluate_in_processes(min(workers, len(blocks)), blocks, tick, done_with)


def eval_states(cfg: EvalInputs) -> tuple[list[tuple[int, int]], Any]:
    """(state id, reset seed) pairs to evaluate on, and the bank they come from (None: eval seeds)."""
    from sim_eval.maniskill.policy_rollout import eval_seed

    e = cfg.eval
    if not e.bank:
        return [(i, eval_seed(e.seed, i)) for i in range(e.n_episodes)], None
    from sim_eval.maniskill import banks

    bank = banks.load_bank(Path(e.bank), banks.scene_settings())
    return list(zip(bank.ids, bank.seeds, strict=True)), bank


def result_settings(cfg: EvalInputs, bank: Any) -> dict:
    """What a result depends on besides method, seed and step: results that differ here must not mix."""
    from omegaconf import OmegaConf

    manifest = Path(cfg.dataset.build.out or ".") / "manifest.json"
    data = json.loads(manifest.read_text()).get("fingerprint") if manifest.is_file() else None
    return {
        "dataset": cfg.dataset.name,
        "data": data,
        "bank": bank.hash if bank else f"eval_seed:{cfg.eval.seed}:{cfg.eval.n_episodes}",
        "max_steps": int(cfg.eval.max_steps),
        "policy": cfg.policy.name,
        "policy_params": OmegaConf.to_container(cfg.policy.params, resolve=True),
        "train_steps": int(cfg.train.steps),
        "batch_size": int(cfg.train.batch_size),
        "horizon": int(cfg.horizon),
    }


def _layout_path(cfg: EvalInputs, step: int) -> Path | None:
    """``<eval.results>/<curation.name>/seed_<seed>/step_<n>.json``, or None when eval.results is unset."""
    if not cfg.eval.results:
        return None
    return Path(cfg.eval.results) / cfg.method / f"seed_{cfg.seed}" / f"step_{step}.json"


def _states_key(settings: dict | None) -> str | None:
    """Short hash of what decides an episode's outcome besides the checkpoint: the states and the step cap
    (per-episode journals and finished results are reused only under the same key)."""
    if not settings:
        return None
    import hashlib

    raw = json.dumps({"bank": settings.get("bank"), "max_steps": settings.get("max_steps")}, sort_keys=True)
    return hashlib.sha256(raw.encode()).hexdigest()[:10]


def _done(folder: Path, states: list[tuple[int, int]]) -> set[int]:
    """The states of ``states`` with a finished episode in ``folder``."""
    from sim_eval.maniskill.checkpoint_eval import finished_episodes

    done = finished_episodes(folder)
    return {i for i, _ in states if i in done}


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
    where = (
        f"bank `{s['bank']['name']}` ({s['bank']['hash']})"
        if s.get("bank")
        else f"evaluation seed {s['seed']}"
    )
    lines = [
        f"{s['n_episodes']} episodes per checkpoint ({where}, at most {s['max_steps']} control steps).",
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
