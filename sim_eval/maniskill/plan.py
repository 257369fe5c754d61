"""Motion plans for the scripted expert as plain data (pure; ``expert.py`` executes them).

A plan is a list of segments. A ``Move`` drives the TCP toward a point given relative to an
*anchor* that is looked up in the simulator while the segment runs, so a regrasp after a drop goes
to wherever the object fell. Positions are metres, world frame; the table top is z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from sim_eval.maniskill.ee_control import GRIPPER_CLOSED, GRIPPER_OPEN

Anchor = Literal["target", "other", "goal", "start", "world"]
OffsetFrame = Literal["world", "gripper"]
YawMode = Literal["keep", "target", "other"]

SAFE_Z = 0.16  # TCP height (m) for moves across the table: clears both objects
PLACE_CLEARANCE = 0.006  # the target's bottom is lowered to this height (m) before release
SETTLE_STEPS = 2  # still frames after the retreat, so the last frame shows the object at rest
MIN_TCP_Z = 0.012  # never command the TCP lower (m): fingertips would scrape the table


@dataclass(frozen=True)
class Move:
    """Drive the TCP to ``anchor + offset`` (or to absolute height ``z`` when given; ``"place"``
    means the target's rest height plus a small clearance, see ``place_height``).

    ``anchor``: "target" / "other" (object centres), "goal" (disc centre on the table), "start"
    (where the TCP was when the segment began) or "world" (the origin: ``offset`` is absolute).
    ``offset_frame`` "gripper" turns the xy offset by the segment's yaw (x along the TCP x axis,
    across the fingers' closing direction). With ``carry`` the point is where the *target's
    centre* should go, and the TCP goes there plus its current offset from the target.
    ``yaw``: "keep" the yaw held at segment start, or align for grasping "target" / "other".
    Ends when within ``tol`` (m) or after ``max_steps`` control steps; ``speed`` caps the
    commanded translation per step (m).
    """

    label: str
    anchor: Anchor
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    offset_frame: OffsetFrame = "world"
    z: float | Literal["place"] | None = None
    gripper: float = GRIPPER_OPEN
    yaw: YawMode = "keep"
    carry: bool = False
    tol: float = 0.01
    max_steps: int = 25
    speed: float = 0.06


@dataclass(frozen=True)
class Grip:
    """Hold the TCP where it is for ``steps`` control steps while commanding ``gripper``."""

    label: str
    gripper: float
    steps: int = 5


@dataclass(frozen=True)
class Idle:
    """Hold still with the gripper as it is, ``steps`` control steps."""

    label: str
    steps: int


@dataclass(frozen=True)
class Wait:
    """Hold still until the episode has ``until`` control steps (nothing when it already has them): a
    policy that has given up and waits for the time limit, so failed episodes are not shorter."""

    label: str
    until: int


@dataclass(frozen=True)
class Stop:
    """End the episode here (the rest of the plan is dropped)."""

    label: str = "stop"


Segment = Move | Grip | Idle | Wait | Stop


def pick_segments(label_prefix: str = "") -> list[Segment]:
    """Approach above the target, descend, close and lift."""
    p = label_prefix
    return [
        Move(f"{p}approach", "target", z=SAFE_Z, yaw="target", tol=0.012),
        Move(f"{p}descend", "target", yaw="target", tol=0.004, speed=0.04, max_steps=20),
        Grip(f"{p}close", GRIPPER_CLOSED, steps=5),
        Move(f"{p}lift", "start", z=SAFE_Z, gripper=GRIPPER_CLOSED, tol=0.015),
    ]


def place_segments(goal_offset: tuple[float, float] = (0.0, 0.0), label_prefix: str = "") -> list[Segment]:
    """Carry the target over the goal (plus ``goal_offset`` in xy, m), lower, release, retreat."""
    p, (ox, oy) = label_prefix, goal_offset
    return [
        Move(f"{p}transport", "goal", (ox, oy, 0.0), z=SAFE_Z, gripper=GRIPPER_CLOSED, carry=True, tol=0.012),
        Move(
            f"{p}lower",
            "goal",
            (ox, oy, 0.0),
            z="place",
            gripper=GRIPPER_CLOSED,
            carry=True,
            tol=0.004,
            speed=0.04,
            max_steps=20,
        ),
        Grip(f"{p}release", GRIPPER_OPEN, steps=4),
        Move(f"{p}retreat", "start", z=SAFE_Z, tol=0.02, max_steps=10),
        Idle(f"{p}settle", SETTLE_STEPS),
    ]


def place_height(rest_z: float) -> float:
    """Centre height (m) to lower the carried target to: its bottom just above the table."""
    return rest_z + PLACE_CLEARANCE


def expert_plan() -> list[Segment]:
    """The clean pick-and-place plan."""
    return pick_segments() + place_segments()


def segment_labels(plan: list[Segment]) -> list[str]:
    return [s.label for s in plan]
