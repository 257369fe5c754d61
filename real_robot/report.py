"""Reads the store into summaries and tables, and writes them (JSON, CSV, Parquet, LaTeX, PNG)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

from ars.common import atomic
from real_robot import times
from real_robot.store import TrialStore
from real_robot.summary import ConfigOutcomes, Summary, latex_table

SUMMARY_COLUMNS = (
    "config",
    "label",
    "n",
    "successes",
    "failures",
    "timeouts",
    "aborted",
    "planned",
    "rate",
    "ci_low",
    "ci_high",
)


def groups(store: TrialStore, configs: list[str] | None = None) -> list[ConfigOutcomes]:
    """Current outcomes per configuration (every session, or the ones named, in that order)."""
    sessions = {s.spec.config: s for s in store.sessions()}
    names = configs if configs is not None else list(sessions)
    for c in names:
        store.require_session(c)
    outcomes: dict[str, list[str]] = defaultdict(list)
    for t in store.current_trials():
        outcomes[t.record.config].append(t.record.outcome)
    return [
        ConfigOutcomes(c, outcomes[c], label=sessions[c].spec.label, planned=sessions[c].spec.planned_trials)
        for c in names
    ]


def trials_frame(store: TrialStore, history: bool = False) -> Any:
    """One row per current trial record (every revision with ``history``), telemetry flattened per screw."""
    import pandas as pd

    sessions = {s.spec.config: s.spec for s in store.sessions()}
    rows = store.all_trials() if history else store.current_trials()
    current = (
        {(t.record.config, t.record.trial): t.revision for t in store.current_trials()} if history else {}
    )
    out = []
    for t in rows:
        r, spec = t.record, sessions[t.record.config]
        row = {
            "config": r.config,
            "label": spec.display,
            "checkpoint": spec.checkpoint,
            "checkpoint_step": spec.checkpoint_step,
            "seed": spec.seed,
            "task": spec.task,
            "cell": spec.cell,
            "trial": r.trial,
            "revision": t.revision,
            "current": (not history) or current[(r.config, r.trial)] == t.revision,
            "outcome": r.outcome,
            "decided_by": r.decided_by,
            "reason": r.reason,
            "note": r.note,
            "operator": r.operator,
            "start_time": r.start_time,
            "end_time": r.end_time,
            "duration_s": r.duration_s,
            "video": r.video,
            "recording": r.recording,
            "telemetry_timeout": (r.telemetry or {}).get("timeout"),
            "peak_torque_nm": (r.telemetry or {}).get("peak_torque_nm"),
            "record_id": t.record_id,
            "supersedes": t.supersedes,
            "logged_at": t.logged_at,
            "logged_from": t.logged_from,
        }
        for s in (r.telemetry or {}).get("screws", []):
            row[f"screw{s['screw']}_rotation_s"] = s.get("rotation_s")
            row[f"screw{s['screw']}_peak_torque_nm"] = s.get("peak_torque_nm")
        out.append(row)
    return pd.DataFrame(out, columns=None if out else ["config", "trial", "revision", "outcome"])


def write_summary(summary: Summary, out_dir: Path, store_where: str, plot: bool = True) -> dict[str, Path]:
    """summary.json (+ .csv, .parquet, .tex, .png) under ``out_dir``; returns the paths written."""
    import pandas as pd

    out_dir = Path(out_dir)
    data = summary.to_json()
    data["_meta"].update(generated_at=times.utc_now(), store=store_where)
    paths = {"json": atomic.write_json(out_dir / "summary.json", data)}
    table = pd.DataFrame(
        [{k: getattr(c, k) for k in SUMMARY_COLUMNS} for c in summary.configs], columns=list(SUMMARY_COLUMNS)
    )
    paths["csv"] = atomic.write_text(out_dir / "summary.csv", table.to_csv(index=False))
    paths["parquet"] = atomic.write_parquet(
        out_dir / "summary.parquet", table, metadata={"interval": "wilson95", "rates": "fraction 0..1"}
    )
    paths["tex"] = atomic.write_text(out_dir / "summary.tex", latex_table(summary))
    if plot:
        from real_robot.plots import success_bars

        png = success_bars(summary, out_dir / "summary.png")
        if png is not None:
            paths["png"] = png
    return paths
