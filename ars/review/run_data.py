"""What the review page shows of a run: every episode the curate stage saw, with its curve and details.

Read once at start-up from the run's own files: ``report.json`` (the run's resolved config),
``curate/scores.jsonl`` (status, error, summary, usage), ``curate/progress.parquet`` (the scorer's native
predictions), ``curate/selection.parquet`` (kept and dropped chunk starts under the run's rule) and the
score cache the config names (ARS events, edits with confidence, ``needs_review``, the trace with the
evidence each event cites). Frames are decoded from the datasets the config names, by episode index only.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ars.common.errors import ArsError
from ars.curation.corrections import as_points


class RunDataError(ArsError, ValueError):
    """A run directory the review page cannot show (named, with what to run first)."""


@dataclass
class EpisodeView:
    """One episode as the review page shows it. Frames are original indices; points are 0..1000."""

    index: int  # global episode index of the run
    dataset: str
    local_index: int
    fingerprint: str
    source: str  # demo | rollout
    outcome: bool | None
    n_frames: int
    fps: float
    instruction: str
    status: str  # ok | failed | unscored
    error: str | None = None
    points: list[int] | None = None  # dense 0..T, the scorer's curve in points
    summary: str = ""
    usage: dict = field(default_factory=dict)
    events: list[dict] = field(default_factory=list)  # with "spans": [[first, last], ...] of cited evidence
    needs_review: bool = False
    min_confidence: int | None = None  # lowest confidence of the scorer's edits and events (1..5)
    kept: list[int] = field(default_factory=list)  # chunk starts kept under the run's rule
    dropped: list[int] = field(default_factory=list)
    second: list[int] | None = None  # compare=: the second scorer's curve in points
    has_frames: bool = True  # False: the dataset was recorded without video
    second_view: EpisodeView | None = None  # compare=: the second run's view of this episode
    # curation=cascade: the progress model's mean uncertainty when the cascade sent it to the teacher
    cascade_uncertainty: float | None = None

    @property
    def last_frame(self) -> int:
        return self.n_frames - 1


def _config(run: Path) -> Any:
    from omegaconf import OmegaConf

    report = run / "report.json"
    if not report.is_file():
        raise RunDataError(f"{run} has no report.json: give a run directory written by `python train.py`")
    cfg = json.loads(report.read_text()).get("config")
    if not cfg:
        raise RunDataError(f"{report} holds no config: rerun the curate stage with `python train.py`")
    return OmegaConf.create(cfg)


def _scores_jsonl(path: Path) -> dict[int, dict]:
    return {int(r["episode_index"]): r for r in map(json.loads, path.read_text().splitlines()) if r}


def _dense(table: Any, last_frame: int) -> list[int]:
    from ars.data.curve import densify

    frames = table["frame_index"].to_numpy(np.int64)
    if "points" in table and not table["points"].isna().any():
        pts = densify(frames, table["points"].to_numpy(np.int64), last_frame, integer=True)
        if pts is not None:
            return [int(v) for v in pts]
    return as_points(densify(frames, table["progress"].to_numpy(np.float64), last_frame)).tolist()


def _input_digest(cfg: Any) -> Any:
    """The score cache's per-episode input digest of the run's scorer (ARS auditing a candidate table)."""
    from ars.data.candidate_table import CandidateTable

    params = cfg.curation.scorer.get("params") or {}
    path = params.get("candidate_file") if cfg.curation.scorer.name == "ars" else None
    return CandidateTable(path).episode_digest if path and Path(path).is_file() else None


def _evidence_spans(trace: list[dict]) -> dict[str, list[int]]:
    spans = {}
    for entry in trace or []:
        data = entry.get("data") or {}
        if isinstance(data, dict) and data.get("evidence_id") and data.get("frame_indices"):
            f = [int(x) for x in data["frame_indices"]]
            spans[str(data["evidence_id"])] = [min(f), max(f)]
    return spans


def _details(view: EpisodeView, score: Any) -> None:
    """ARS details from the cached score: events with their evidence spans, needs_review, confidence."""
    spans = _evidence_spans(score.trace)
    view.events = [
        {**e, "spans": [spans[i] for i in e.get("evidence_ids", []) if i in spans]}
        for e in score.events or []
    ]
    view.needs_review = bool((score.extra or {}).get("needs_review", False))
    conf = [
        int(x["confidence"]) for x in (score.extra or {}).get("edits", []) if x.get("confidence") is not None
    ]
    conf += [int(e["confidence"]) for e in score.events or [] if e.get("confidence") is not None]
    view.min_confidence = min(conf) if conf else None
    view.summary = view.summary or score.summary
    view.usage = view.usage or score.usage


def _review_queue(curate: Path) -> dict[int, float]:
    """episode index -> the model's uncertainty, for the episodes a cascade queued for review."""
    path = curate / "review_queue.json"
    if not path.is_file():
        return {}
    entries = json.loads(path.read_text()).get("episodes") or []
    return {int(e["episode_index"]): float(e["uncertainty"]) for e in entries}


@dataclass
class RunData:
    run: Path
    cfg: Any
    episodes: dict[int, EpisodeView]
    catalog: Any
    keys: dict[int, Any]  # global index -> EpisodeKey
    scorer: str
    compare: Path | None = None
    compare_scorer: str | None = None

    @classmethod
    def load(cls, run: Path, compare: Path | None = None) -> RunData:
        import pandas as pd

        from ars.scoring.run_config import open_catalog
        from ars.scoring.score_cache import ScoreCache

        run = Path(run).resolve()
        cur = run / "curate"
        for name in ("scores.jsonl", "selection.parquet", "summary.json"):
            if not (cur / name).is_file():
                raise RunDataError(
                    f"{cur / name} is missing: run the curate stage first (`python train.py run_dir=... "
                    "stages=[curate]`)"
                )
        cfg = _config(run)
        summary = json.loads((cur / "summary.json").read_text())
        provenance = summary.get("scorer") or {}
        catalog = open_catalog(cfg)
        keys = {k.index: k for k in catalog.keys()}
        logged = _scores_jsonl(cur / "scores.jsonl")
        prog = pd.read_parquet(cur / "progress.parquet") if (cur / "progress.parquet").is_file() else None
        by_ep = dict(tuple(prog.groupby("episode_index"))) if prog is not None else {}
        sel = pd.read_parquet(cur / "selection.parquet")
        sel_by = dict(tuple(sel.groupby("episode_index")))
        cache = None
        if provenance.get("scorer") != "none":
            cache = ScoreCache(Path(cfg.paths.cache_dir), provenance, _input_digest(cfg))
        teacher = (summary.get("cascade") or {}).get("teacher")  # the cascade's teacher scored some
        teacher_cache = ScoreCache(Path(cfg.paths.cache_dir), teacher) if teacher else None
        queued = _review_queue(cur)
        episodes = {}
        for i, k in keys.items():
            if i not in sel_by and i not in logged:
                continue  # not part of this run's curation (dataset.max_episodes)
            t = catalog.open(k)
            row = logged.get(i, {})
            v = EpisodeView(
                i,
                k.dataset,
                k.local_index,
                t.fingerprint,
                t.source,
                t.outcome,
                t.n_frames,
                t.fps,
                t.instruction,
                row.get("status", "unscored"),
                row.get("error"),
                summary=row.get("summary") or "",
                usage=row.get("usage") or {},
            )
            v.has_frames = not catalog.part(k).frameless
            if i in by_ep and v.status == "ok":
                v.points = _dense(by_ep[i], t.last_frame)
            v.cascade_uncertainty = queued.get(i)
            by_teacher = teacher_cache is not None and row.get("scorer") == teacher.get("scorer")
            use = teacher_cache if by_teacher else cache
            if use is not None and v.status == "ok":
                score = use.get(t)
                if score is not None:
                    _details(v, score)
            s = sel_by.get(i)
            if s is not None:
                v.kept = [int(f) for f in s.loc[s["kept"], "frame_index"]]
                v.dropped = [int(f) for f in s.loc[~s["kept"], "frame_index"]]
            episodes[i] = v
        data = cls(run, cfg, episodes, catalog, keys, str(provenance.get("scorer", "none")))
        if compare is not None:
            data.add_comparison(Path(compare))
        return data

    def add_comparison(self, other: Path) -> None:
        """The second scorer's view of the same episodes (``compare=<run>``, a curated run over the same
        datasets), matched by dataset and dataset episode index: its curve, status, events and summary."""
        other = Path(other).resolve()
        if not (other / "curate" / "scores.jsonl").is_file():
            raise RunDataError(f"compare={other}: not a curated run (no curate/scores.jsonl)")
        second = RunData.load(other)
        by = {(v.dataset, v.local_index): v for v in second.episodes.values()}
        matched = 0
        for v in self.episodes.values():
            w = by.get((v.dataset, v.local_index))
            if w is not None and w.fingerprint == v.fingerprint:
                v.second, v.second_view = w.points, w
                matched += 1
        if not matched:
            raise RunDataError(f"compare={other}: none of its episodes is one of this run's (same datasets?)")
        self.compare, self.compare_scorer = other, second.scorer
