"""The cascade of the curate stage (``curation=cascade``): the progress model scores every episode, the
teacher scorer the model's labelled episodes and those it is least sure of
(:mod:`ars.curation.cascade_route`).

Both go through the same executor and score cache as any scorer (``curation.executor``, Ray included), so
a rerun rescores nothing. A teacher failure keeps the model's curve for that episode (counted). What the
cascade did not spend is estimated from the teacher's measured usage per episode (its score records'
``usage``: queries and input tokens per agent) times the episodes that kept the model's curve.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ars.common import atomic
from ars.curation.cascade_route import Routing, route
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import EpisodeKey
from ars.scorers import make_scorer
from ars.scoring.curate_inputs import CurateInputs
from ars.scoring.executor import score_configured
from ars.scoring.run_config import scorer_params
from ars.scoring.score_cache import ScoreCache

log = logging.getLogger(__name__)
QUEUE_FILE = "review_queue.json"


@dataclass(frozen=True)
class CascadeResult:
    """The merged scores (episode key -> score) and what goes into ``summary.json`` under ``cascade``."""

    scores: dict[EpisodeKey, EpisodeScore]
    summary: dict[str, Any]
    routing: Routing


def labelled_keys(
    model_folder: Path, keys: list[EpisodeKey], roots: dict[str, str]
) -> tuple[set, str | None]:
    """The episodes of ``keys`` the model was trained on, from its distillation run's ``summary.json``
    (the folder above ``model/``), matched by resolved dataset root and local index; ``roots``: dataset
    name -> root. Returns (keys, a note when the record is missing)."""
    summary = Path(model_folder).resolve().parent / "summary.json"
    if not summary.is_file():
        return set(), f"no distillation summary at {summary}: no episode is treated as labelled"
    by_root = (json.loads(summary.read_text()).get("episodes") or {}).get("labelled_by_dataset")
    if by_root is None:
        return set(), f"{summary} lists no labelled_by_dataset: no episode is treated as labelled"
    wanted = {(str(Path(r).resolve()), int(i)) for r, idx in by_root.items() for i in idx}
    found = {k for k in keys if (str(Path(roots[k.dataset]).resolve()), k.local_index) in wanted}
    return found, None


def usage_per_episode(scores: list[EpisodeScore]) -> dict[str, Any]:
    """Mean model queries and input/output tokens per episode over the scores that record usage."""
    measured = [s for s in scores if s.status == "ok" and s.usage]
    if not measured:
        return {"episodes_measured": 0, "queries": 0.0, "input_tokens": 0.0, "output_tokens": 0.0}

    def total(s: EpisodeScore, key: str) -> float:
        return float(sum((u or {}).get(key, 0) for u in s.usage.values()))

    return {
        "episodes_measured": len(measured),
        "queries": float(np.mean([total(s, "queries") for s in measured])),
        "input_tokens": float(np.mean([total(s, "prompt_tokens") for s in measured])),
        "output_tokens": float(np.mean([total(s, "completion_tokens") for s in measured])),
    }


def run_cascade(
    cfg: CurateInputs,
    to_score: list[EpisodeKey],
    trajs: dict[EpisodeKey, Any],
    model: Any,
    model_cache: ScoreCache,
    references: Path | None,
    out: Path,
) -> CascadeResult:
    """Score ``to_score`` with the model, route, score the teacher's share, merge; writes
    ``out/review_queue.json`` when ``curation.cascade.review_queue``."""
    c = cfg.curation.cascade
    model_scores = score_configured(cfg, to_score, trajs.__getitem__, model, model_cache)
    ok = {k: s for k, s in model_scores.items() if s.status == "ok"}
    by_index = {k.index: k for k in to_score}
    note = None
    labelled: set = set()
    if c.labelled:
        roots = {str(e.name): str(e.root) for e in cfg.dataset.datasets}
        labelled, note = labelled_keys(model.folder, to_score, roots)
    uncertainty = {k.index: float(s.extra["uncertainty_mean"]) for k, s in ok.items()}
    routing = route(uncertainty, {k.index for k in labelled}, c.teacher_share, c.threshold, len(to_score))
    teacher = make_scorer(c.teacher.name, **scorer_params(cfg, references, c.teacher))
    teacher_keys = [by_index[i] for i in routing.teacher]
    teacher_scores: dict = {}
    if teacher_keys:
        cache = ScoreCache.of(Path(cfg.paths.cache_dir), teacher)
        teacher_scores = score_configured(cfg, teacher_keys, trajs.__getitem__, teacher, cache)
    merged = dict(model_scores)
    teacher_failed = []
    for k in teacher_keys:
        s = teacher_scores.get(k)
        if s is not None and s.status == "ok":
            merged[k] = s
        else:
            teacher_failed.append(k.index)
    kept_model = len(routing.model) + len(teacher_failed)
    usage = usage_per_episode([teacher_scores[k] for k in teacher_keys if k in teacher_scores])
    summary = {
        "teacher": teacher.provenance(),
        "teacher_share": float(c.teacher_share),
        "threshold": None if c.threshold is None else float(c.threshold),
        "cap": routing.cap,
        "episodes": {
            "scored": len(to_score),
            "model": kept_model,
            "teacher": len(teacher_keys) - len(teacher_failed),
            "teacher_labelled": len(routing.labelled),
            "teacher_routed": len(routing.routed),
            "teacher_failed_kept_model": len(teacher_failed),
            "model_failed": len(to_score) - len(ok),
        },
        "teacher_episode_share": (len(teacher_keys) / len(to_score)) if to_score else None,
        "routed": [{"episode_index": i, "uncertainty": round(uncertainty[i], 6)} for i in routing.routed],
        "uncertainty": _quantiles(list(uncertainty.values())),
        "teacher_usage_per_episode": usage,
        "not_spent": {
            "episodes": kept_model,
            "queries": usage["queries"] * kept_model,
            "input_tokens": usage["input_tokens"] * kept_model,
            "estimate": "teacher usage per episode (measured on the episodes it scored) x episodes kept on "
            "the model's curve"
            + ("" if usage["episodes_measured"] else "; this teacher records no model usage"),
        },
        "notes": [note] if note else [],
    }
    queue = out / QUEUE_FILE
    queue.unlink(missing_ok=True)
    if c.review_queue:
        atomic.write_json(
            queue,
            {
                "reason": "routed to the teacher by the cascade: the progress model was least sure",
                "episodes": summary["routed"],
            },
        )
        summary["review_queue"] = str(queue)
    log.info(
        "cascade: %d episode(s) on the model's curve, %d on the teacher's (%d labelled, %d routed)",
        kept_model,
        summary["episodes"]["teacher"],
        len(routing.labelled),
        len(routing.routed),
    )
    return CascadeResult(merged, summary, routing)


def _quantiles(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p90": None, "max": None}
    v = np.asarray(values)
    return {"median": float(np.median(v)), "p90": float(np.quantile(v, 0.9)), "max": float(v.max())}
