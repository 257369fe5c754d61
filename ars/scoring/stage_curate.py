"""The curate stage: score every episode, apply the selection rule, write the chunk selection.

Writes under ``<run_dir>/curate/``: ``progress.parquet`` (native predictions; ``points`` + scale metadata
for integer scorers), ``scores.jsonl`` (status, error, usage and provenance per episode),
``selection.parquet`` (``episode_index, frame_index, progress, delta, kept, source`` + ``dataset,
dataset_episode_index``), ``summary.json`` and ``progress_curves.png``.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from ars.common import atomic
from ars.curation.rules import select
from ars.data.curve import Curve, densify
from ars.reports import plots
from ars.reports.usage_summary import usage_markdown, usage_table
from ars.scorers import make_scorer
from ars.scoring import demo_references
from ars.scoring.curate_inputs import CurateInputs
from ars.scoring.executor import score_configured
from ars.scoring.run_config import frames_needed, open_catalog, rule_config, scorer_params
from ars.scoring.score_cache import ScoreCache

log = logging.getLogger(__name__)
OUTPUTS = (
    "progress.parquet",
    "scores.jsonl",
    "selection.parquet",
    "summary.json",
    "progress_curves.png",
    "review_queue.json",
)


def run(cfg: Any, run_dir: Path) -> dict[str, Any]:
    """Run the stage on a composed config (its :class:`CurateInputs`); returns the stage's report entry."""
    return curate(CurateInputs.of(cfg), run_dir)


def curate(cfg: CurateInputs, run_dir: Path) -> dict[str, Any]:
    """Score, select and write ``<run_dir>/curate/``; returns the report entry (summary + ``markdown``)."""
    out = Path(run_dir) / "curate"
    out.mkdir(parents=True, exist_ok=True)
    for name in OUTPUTS:  # a rerun into the same run directory must not leave an older run's files
        (out / name).unlink(missing_ok=True)
    c = cfg.curation
    rule = rule_config(cfg)
    catalog = open_catalog(cfg)
    keys = catalog.keys()
    if cfg.dataset.max_episodes:
        keys = [k for k in keys if k.local_index < cfg.dataset.max_episodes]
    trajs = {k: catalog.open(k) for k in keys}  # validates every episode up front, names the bad one
    to_score = [k for k in keys if c.score_demos or trajs[k].source == "rollout"]
    if frames_needed(cfg):  # only the datasets it scores need video (demos may have none)
        catalog.require_frames({k.dataset for k in to_score})

    review = _open_review(cfg) if c.review else None
    if review is not None:  # excluded episodes are left out before scoring: no model time on them
        from ars.scoring.review_overlay import excluded

        gone = excluded(review["decisions"], trajs)
        keys = [k for k in keys if k not in gone]
        to_score = [k for k in to_score if k not in gone]
    scores = {}
    cascade_summary = None
    scoring_s = 0.0
    provenance: dict[str, Any] = {"scorer": "none"}
    if c.scorer.name != "none":
        refs = None
        if demo_references.wanted(OmegaConf.to_container(c.scorer.params)):
            refs = demo_references.write(catalog, keys, Path(cfg.paths.cache_dir), cfg.dataset.camera)
        scorer = make_scorer(c.scorer.name, **scorer_params(cfg, refs))
        provenance = scorer.provenance()
        cache = ScoreCache.of(Path(cfg.paths.cache_dir), scorer)
        check = getattr(scorer, "check_episodes", None)
        if check is not None:  # e.g. the progress model: its camera and tasks, before any episode runs
            check([trajs[k] for k in to_score])
        t_score = time.perf_counter()
        if c.cascade.enabled:
            from ars.scoring.cascade import run_cascade

            cascaded = run_cascade(cfg, to_score, trajs, scorer, cache, refs, out)
            scores, cascade_summary = cascaded.scores, cascaded.summary
        else:
            scores = score_configured(cfg, to_score, trajs.__getitem__, scorer, cache)
        scoring_s = time.perf_counter() - t_score
    if review is not None:
        scores, review = _apply_review(review, trajs, scores)

    curves, failed, unscored_demos, unscored_roll, rows, score_log = [], [], [], [], [], []
    scale = None
    for k in keys:
        t = trajs[k]
        s = scores.get(k)
        if s is None and t.source == "demo":
            unscored_demos.append((k.index, t.last_frame))
            continue
        if s is None:
            unscored_roll.append((k.index, t.last_frame, t.outcome))
            continue
        score_log.append(
            {
                "episode_index": k.index,
                "dataset": k.dataset,
                "dataset_episode_index": k.local_index,
                "status": s.status,
                "scorer": (s.provenance or {}).get("scorer"),
                "error": s.error,
                "usage": s.usage,
                "summary": s.summary,
            }
        )
        if s.status != "ok":
            if t.source == "rollout":
                failed.append(k.index)
            else:
                unscored_demos.append((k.index, t.last_frame))
            continue
        frames = np.asarray(s.frames, dtype=np.int64)
        points = None
        if s.points is not None:
            points = densify(frames, np.asarray(s.points), t.last_frame, integer=True)
            scale = s.scale
        curves.append(
            Curve(
                k.index,
                densify(frames, np.asarray(s.progress), t.last_frame),
                points,
                s.scale if points is not None else None,
                t.source,
                t.outcome,
            )
        )
        rows.append(
            pd.DataFrame(
                {
                    "episode_index": k.index,
                    "frame_index": frames,
                    "progress": s.progress,
                    **({"points": s.points} if s.points is not None else {}),
                    "source": t.source,
                    "dataset": k.dataset,
                    "dataset_episode_index": k.local_index,
                }
            )
        )

    atomic.write_text(out / "scores.jsonl", "".join(json.dumps(r, default=str) + "\n" for r in score_log))
    if rows:  # what was scored stays readable even when the run stops below min_completion
        prog = pd.concat(rows, ignore_index=True)
        from ars.data.progress_table import FINGERPRINT_KEY, SCALE_KEY, catalog_fingerprint

        meta = {FINGERPRINT_KEY: catalog_fingerprint(catalog)}  # ars.distill checks it against its data
        atomic.write_parquet(
            out / "progress.parquet", prog, meta | ({SCALE_KEY: str(scale)} if scale else {})
        )
    if c.scorer.name != "none":  # vanilla and expert_only score nothing: there is no completion to check
        require_completion(scores, to_score, c.min_completion)
    sel = select(
        curves, rule, demo_episodes=unscored_demos, failed_episodes=failed, unscored_rollouts=unscored_roll
    )
    by_index = {k.index: k for k in keys}
    table = sel.table.copy()
    table["dataset"] = [by_index[i].dataset for i in table.episode_index]
    table["dataset_episode_index"] = [by_index[i].local_index for i in table.episode_index]
    table = table.sort_values(["episode_index", "frame_index"], kind="stable").reset_index(drop=True)

    atomic.write_parquet(out / "selection.parquet", table)

    outcomes = [trajs[k].outcome for k in keys if trajs[k].source == "rollout"]
    summary = {
        **sel.summary,
        "curation": c.name,
        "scorer": provenance,
        "dataset": cfg.dataset.name,
        "episodes": {
            "demo": sum(trajs[k].source == "demo" for k in keys),
            "rollout": sum(trajs[k].source == "rollout" for k in keys),
            "rollout_success": sum(o is True for o in outcomes),
            "rollout_failure": sum(o is False for o in outcomes),
        },
    }
    summary["diagnostics"] = progress_diagnostics(curves, rule.horizon)
    summary["seconds"] = {"scoring": round(scoring_s, 2), "episodes_scored": len(to_score)}
    if review is not None:
        summary["review"] = review
    if cascade_summary is not None:
        summary["cascade"] = cascade_summary
    agentic = [scores[k] for k in to_score if k in scores and scores[k].trace]
    if agentic:
        summary["ars_usage"] = usage_table(agentic)
        summary["episode_views"] = _episode_views(agentic, trajs, by_index, out / "episodes", c.plot_episodes)
    plot = plots.progress_curves(
        curves,
        table,
        rule.horizon,
        out / "progress_curves.png",
        f"{c.name}: rule={rule.name}",
        c.plot_episodes,
    )
    summary["plot"] = str(plot) if plot else None
    atomic.write_json(out / "summary.json", summary)
    for w in summary["warnings"]:
        log.warning(w)
    return {**summary, "markdown": _markdown(summary, out)}


def _open_review(cfg: CurateInputs) -> dict:
    """``curation.review``'s store: its path, revision and the decisions in force."""
    from ars.curation.review_store import ReviewStore, ReviewStoreError, dataset_identity

    path = Path(cfg.curation.review)
    if not path.is_file():
        raise ReviewStoreError(
            f"curation.review={path}: no review store there; make one with `python -m ars.review run=<run>`"
        )
    store = ReviewStore(
        path, dataset_identity(str(cfg.dataset.name), [str(d.name) for d in cfg.dataset.datasets])
    )
    revision = store.revision()  # the decisions up to it: one added while the run reads is not claimed
    return {"store": str(path.resolve()), "revision": revision, "decisions": store.current(upto=revision)}


def _apply_review(review: dict, trajs: dict, scores: dict) -> tuple[dict, dict]:
    """(scores with the store's corrections, what the store changed: counts per kind of decision)."""
    from ars.scoring.review_overlay import overlay

    o = overlay(review["decisions"], trajs, scores)
    info = {"store": review["store"], "revision": review["revision"], **o.counts}
    info["excluded_episodes"] = sorted(k.index for k in o.excluded)
    log.info("review store %s (revision %d): %s", review["store"], review["revision"], o.counts)
    return o.scores, info


def require_completion(scores: dict, to_score: list, minimum: float) -> None:
    """Raise ``CurationIncomplete`` (counts, top 3 failure reasons) when fewer than ``minimum`` of the
    episodes to score were scored."""
    from collections import Counter

    from ars.scoring.errors import CurationIncomplete

    if not to_score:
        return
    ok = sum(1 for k in to_score if k in scores and scores[k].status == "ok")
    if ok >= minimum * len(to_score):
        return
    why = Counter(
        (scores[k].error or "no reason recorded")[:160] if k in scores else "not scored"
        for k in to_score
        if k not in scores or scores[k].status != "ok"
    )
    raise CurationIncomplete(ok, len(to_score), minimum, why.most_common(3))


def progress_diagnostics(curves: list, horizon: int) -> dict[str, Any]:
    """`app:progress-diagnostics` over the scored rollouts (integer points when the scorer has them):
    the share of candidate chunks with zero increment, and by outcome label the share of non-increasing
    adjacent intervals on successful trajectories and of increasing ones on failed trajectories (for
    outcome-conditioned runs the label is the outcome the scorer was told). Fractions, None when empty."""
    from ars.metrics.diagnostics import outcome_interval_shares, zero_increment_share

    rollouts = [c for c in curves if c.source == "rollout"]
    dense = {c.episode_index: (c.points if c.points is not None else c.progress) for c in rollouts}
    labelled = [c for c in rollouts if c.outcome is not None]
    outcome = {c.episode_index: bool(c.outcome) for c in labelled}

    def frac(share: Any) -> float | None:
        return share.fraction if share.total else None

    zero = zero_increment_share(dense, horizon)
    shares = outcome_interval_shares({c.episode_index: dense[c.episode_index] for c in labelled}, outcome)
    return {
        "zero_increment_chunks": frac(zero),
        "candidate_chunks": zero.total,
        "success_non_increasing_intervals": frac(shares.success_non_increasing),
        "failure_increasing_intervals": frac(shares.failure_increasing),
    }


def _episode_views(scores, trajs, by_index, folder: Path, n: int) -> list[str]:
    """Timeline PNG and Rerun recording of the first ``n`` successfully scored agentic episodes."""
    from ars.reports.episode_views import rerun_recording, timeline_png

    written = []
    for s in [s for s in scores if s.status == "ok"][:n]:
        t = trajs[by_index[s.episode_index]]
        written.append(str(timeline_png(s, t, folder / f"ep{s.episode_index:05d}.png")))
        written.append(str(rerun_recording(s, t, folder / f"ep{s.episode_index:05d}.rrd")))
    return written


def _markdown(s: dict[str, Any], out: Path) -> str:
    ratio = (
        "null (no rollout candidates)" if s["retained_ratio"] is None else f"{100 * s['retained_ratio']:.1f}%"
    )
    ep = s["episodes"]
    lines = [
        f"Curation `{s['curation']}`: scorer `{s['scorer'].get('scorer')}`, rule `{s['rule']}`, "
        f"horizon H={s['horizon']}, units {s['units']}.",
        "",
        f"- **Retained ratio: {ratio}** ({s['rollout_kept']} of {s['rollout_candidates']} rollout chunks, "
        "micro-averaged)",
        f"- Episodes: {ep['demo']} demos (all {s['demo_chunks']} chunks kept), {ep['rollout']} rollouts "
        f"({ep['rollout_success']} success, {ep['rollout_failure']} failure)",
        "- Chunks with Δ = 0: "
        + ("n/a" if s["zero_delta_fraction"] is None else f"{100 * s['zero_delta_fraction']:.1f}%"),
        f"- Rollouts whose scorer failed (left out): {s['n_failed_episodes']}",
    ]
    if s.get("per_bin"):
        lines += [
            "",
            "| bin | p range | candidates | kept | threshold Δ (min kept) | ties dropped |",
            "|---|---|---|---|---|---|",
        ]
        last = len(s["per_bin"]) - 1
        for b in s["per_bin"]:
            thr = b["threshold"]
            thr = "–" if thr is None else (f"{thr}" if isinstance(thr, int) else f"{thr:.4g}")
            close = "]" if b["bin"] == last else ")"
            lines.append(
                f"| {b['bin']} | [{b['low']:.3f}, {b['high']:.3f}{close} | {b['candidates']} | {b['kept']} "
                f"| {thr} | {b['tied_dropped']} |"
            )
    if s.get("review"):
        r = s["review"]
        lines.append(
            f"- Review store `{r['store']}` (revision {r['revision']}): {r['correct']} curve(s) corrected, "
            f"{r['exclude']} episode(s) excluded, {r['accept']} accepted, {r['stale']} stale decision(s) "
            "ignored (made on other data)"
        )
    if s.get("cascade"):
        cc, e = s["cascade"], s["cascade"]["episodes"]
        ns = cc["not_spent"]
        lines.append(
            f"- Cascade: {e['model']} episode(s) on the model's curve, {e['teacher']} on the teacher's "
            f"(`{cc['teacher'].get('scorer')}`: {e['teacher_labelled']} labelled, "
            f"{e['teacher_routed']} routed for uncertainty, cap {cc['cap']}); not spent: about "
            f"{ns['queries']:.0f} teacher queries and {ns['input_tokens']:.0f} input tokens"
        )
    for w in s["warnings"]:
        lines.append(f"- WARNING: {w}")
    if s.get("ars_usage"):
        lines += ["", *usage_markdown(s["ars_usage"])]
    if s.get("plot"):
        lines += ["", f"![progress curves]({Path(s['plot']).relative_to(out.parent)})"]
    views = [Path(v) for v in s.get("episode_views") or [] if v.endswith(".png")]
    if views:
        lines += [
            "",
            "Per-episode ARS timelines (Rerun recordings `.rrd` beside them, open with `rerun FILE`):",
        ]
        lines += [f"![{v.stem}]({v.relative_to(out.parent)})" for v in views]
    files = [
        f"`{out / n}`"
        for n in ("selection.parquet", "summary.json", "progress.parquet")
        if (out / n).exists()
    ]
    lines += ["", "Files: " + ", ".join(files)]
    return "\n".join(lines)
