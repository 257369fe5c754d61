"""The acceptance table: one ``Step`` per check, printed and written as ``acceptance.json``."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ars.common import atomic

STATUSES = ("pass", "fail", "skip")


@dataclass
class Step:
    """``status``: pass | fail | skip; ``reason`` (and ``fix``, the change to make) for anything but pass;
    ``figures``: what was measured (seconds, tokens, memory, steps/s ...)."""

    name: str
    status: str
    seconds: float = 0.0
    figures: dict[str, Any] = field(default_factory=dict)
    reason: str | None = None
    fix: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class Failed(Exception):
    """A step that ran and failed: ``reason`` and the ``fix`` to make."""

    def __init__(self, reason: str, fix: str | None = None, figures: dict | None = None) -> None:
        super().__init__(reason)
        self.reason, self.fix, self.figures = reason, fix, figures or {}


class Skipped(Exception):
    def __init__(self, reason: str, fix: str | None = None) -> None:
        super().__init__(reason)
        self.reason, self.fix = reason, fix


def timed(
    name: str, fn: Callable[[], dict], explain: Callable[[BaseException], tuple[str, str | None]]
) -> Step:
    """Run ``fn`` (its figures) as step ``name``: Failed / Skipped become fail / skip, any other exception
    a fail whose reason and fix come from ``explain``; never raises (KeyboardInterrupt aside)."""
    t0 = time.perf_counter()
    try:
        figures = fn() or {}
        return Step(name, "pass", round(time.perf_counter() - t0, 2), figures)
    except Skipped as e:
        return Step(name, "skip", round(time.perf_counter() - t0, 2), reason=e.reason, fix=e.fix)
    except Failed as e:
        return Step(name, "fail", round(time.perf_counter() - t0, 2), e.figures, e.reason, e.fix)
    except Exception as e:  # noqa: BLE001 - every failure is a row of the table, never a crash
        reason, fix = explain(e)
        return Step(name, "fail", round(time.perf_counter() - t0, 2), reason=reason, fix=fix)


def _figures(f: dict[str, Any]) -> str:
    def show(v: Any) -> str:
        return f"{v:.3g}" if isinstance(v, float) else str(v)

    return ", ".join(f"{k}={show(v)}" for k, v in f.items())


def table(steps: list[Step]) -> str:
    """The closing table: one row per step, then the changes to make for every failure."""
    width = max(len(s.name) for s in steps)
    lines = [f"{'step':{width}s}  status  seconds  figures / reason", "-" * (width + 40)]
    for s in steps:
        what = _figures(s.figures) if s.status == "pass" else (s.reason or "")
        if s.status == "fail" and s.figures:
            what += f" ({_figures(s.figures)})"
        lines.append(f"{s.name:{width}s}  {s.status.upper():6s}  {s.seconds:7.1f}  {what}")
    fixes = [s for s in steps if s.status != "pass" and s.fix]
    if fixes:
        lines += ["", "What to change:"]
        lines += [f"- {s.name}: {s.fix}" for s in fixes]
    n = {k: sum(s.status == k for s in steps) for k in STATUSES}
    lines += ["", f"{n['pass']} passed, {n['fail']} failed, {n['skip']} skipped"]
    return "\n".join(lines)


def write(steps: list[Step], out: Path) -> Path:
    return atomic.write_json(Path(out) / "acceptance.json", {"steps": [s.to_dict() for s in steps]})
