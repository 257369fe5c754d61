"""Everything one ARS run holds between tool calls (pure data; the session drives it)."""

from __future__ import annotations

from dataclasses import InitVar, dataclass, field
from typing import Any

from ars.data.trajectory import Trajectory
from ars.harness.evidence import EvidenceLog
from ars.harness.frame_cache import FrameCache
from ars.harness.progress import ProgressCurve
from ars.harness.settings import HarnessSettings
from ars.harness.timeline import Timeline
from ars.harness.workflows import Workflow


@dataclass
class Result:
    """A tool's answer. ``media`` (uint8 images) is for the model only, never written to traces."""

    ok: bool
    message: str
    data: dict = field(default_factory=dict)
    media: list[Any] = field(default_factory=list)

    def to_dict(self) -> dict:
        d: dict[str, Any] = {"ok": self.ok, "message": self.message, "data": self.data}
        if self.media:
            d["media"] = self.media
        return d


def blocked(message: str, **data: Any) -> Result:
    return Result(False, "blocked: " + message, dict(data))


@dataclass
class State:
    trajectory: Trajectory
    workflow: Workflow
    settings: HarnessSettings
    outcome: bool | None = None
    references: list[dict] = field(default_factory=list)
    hints: str = ""
    stage: str = "E"
    timeline: Timeline = field(default_factory=Timeline)
    evidence: EvidenceLog = field(default_factory=EvidenceLog)
    curve: ProgressCurve | None = None
    validated: bool = False
    summary: str | None = None
    needs_review: bool = False
    turns: dict[str, int] = field(default_factory=dict)
    failed: str | None = None
    frame_cache: InitVar[FrameCache | None] = None
    frames: FrameCache = field(init=False)  # decoded frames kept between calls (given, or default-sized)

    def __post_init__(self, frame_cache: FrameCache | None) -> None:
        self.frames = frame_cache if frame_cache is not None else FrameCache(self.trajectory.frames_at)

    @property
    def last_frame(self) -> int:
        return self.trajectory.last_frame

    @property
    def agent(self) -> str:
        return "primary" if self.stage == "done" else self.workflow.agent(self.stage)
