"""The run's top-level report: ``report.json`` (machine-readable) and ``report.md`` (for people)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ars import atomic


def write(run_dir: Path, config: dict, stages: dict[str, dict[str, Any]]) -> tuple[Path, Path]:
    """Write both reports; each stage contributes a dict with ``markdown`` (str) and any other fields."""
    run_dir = Path(run_dir)
    data = {
        "run_dir": str(run_dir),
        "stages": {k: {kk: vv for kk, vv in v.items() if kk != "markdown"} for k, v in stages.items()},
        "config": config,
    }
    js = atomic.write_json(run_dir / "report.json", data)
    lines = [f"# ARS-Learn run report\n\nRun directory: `{run_dir}`\n"]
    for name, v in stages.items():
        lines.append(f"## {name}\n\n{v.get('markdown', '').strip()}\n")
    md = atomic.write_text(run_dir / "report.md", "\n".join(lines))
    return js, md
