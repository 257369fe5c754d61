"""The run's top-level report: ``report.json`` (machine-readable) and ``report.md`` (for people).

Rerunning some stages into an existing run directory (``stages=[evaluate]``) updates their sections and
keeps the others.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ars.common import atomic

ORDER = ("curate", "train", "evaluate")


def write(run_dir: Path, config: dict, stages: dict[str, dict[str, Any]]) -> tuple[Path, Path]:
    """Write both reports; each stage contributes a dict with ``markdown`` (str) and any other fields."""
    run_dir = Path(run_dir)
    merged: dict[str, dict[str, Any]] = {}
    old = run_dir / "report.json"
    if old.is_file():
        try:
            merged = json.loads(old.read_text()).get("stages", {})
        except json.JSONDecodeError:
            merged = {}
    merged.update(stages)
    merged = {
        k: merged[k] for k in sorted(merged, key=lambda s: ORDER.index(s) if s in ORDER else len(ORDER))
    }
    data = {"run_dir": str(run_dir), "stages": merged, "config": config}
    js = atomic.write_json(run_dir / "report.json", data)
    lines = [f"# ARS-Learn run report\n\nRun directory: `{run_dir}`\n"]
    for name, v in merged.items():
        lines.append(f"## {name}\n\n{v.get('markdown', '').strip()}\n")
    md = atomic.write_text(run_dir / "report.md", "\n".join(lines))
    return js, md
