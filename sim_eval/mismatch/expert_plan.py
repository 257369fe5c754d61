"""The benchmark expert's plan (pure): the demo expert's pick and place, carried at a height that clears
the other object, and ending at the release (after it nothing advances the task, so nothing after it is
recorded). ``verify_tail`` retreats and settles, unrecorded, before the success check.
"""

from __future__ import annotations

from sim_eval.maniskill.ee_control import GRIPPER_CLOSED, GRIPPER_OPEN
from sim_eval.maniskill.objects import ShapeSpec
from sim_eval.maniskill.plan import SAFE_Z, Grip, Idle, Move, Segment

CARRY_MARGIN = 0.03  # metres between the carried object's bottom and the other object's top


def carry_height(target: ShapeSpec, other: ShapeSpec) -> float:
    """TCP height (m) for moves across the table: the target hangs about its rest height below the TCP,
    so its bottom clears the other object's top (twice its rest height) by ``CARRY_MARGIN``."""
    return max(SAFE_Z, 2 * other.rest_z + target.rest_z + CARRY_MARGIN)


def benchmark_plan(target: ShapeSpec, other: ShapeSpec) -> list[Segment]:
    z = carry_height(target, other)
    return [
        Move("approach", "target", z=z, yaw="target", tol=0.012),
        Move("descend", "target", yaw="target", tol=0.004, speed=0.04, max_steps=25),
        Grip("close", GRIPPER_CLOSED, steps=5),
        Move("lift", "start", z=z, gripper=GRIPPER_CLOSED, tol=0.015),
        Move("transport", "goal", z=z, gripper=GRIPPER_CLOSED, carry=True, tol=0.012),
        Move(
            "lower",
            "goal",
            z="place",
            gripper=GRIPPER_CLOSED,
            carry=True,
            tol=0.004,
            speed=0.04,
            max_steps=25,
        ),
        Grip("release", GRIPPER_OPEN, steps=4),
    ]


def verify_tail() -> list[Segment]:
    """Retreat and settle (not recorded) so the success check sees the object at rest, released."""
    return [Move("retreat", "start", z=SAFE_Z, tol=0.02, max_steps=12), Idle("settle", 5)]
