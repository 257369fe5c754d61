"""Deliberate mistakes for mixed-quality rollouts (pure: fault plans and the motion plans they make).

A ``FaultPlan`` is drawn from a seeded RNG (``sample_fault_plan``); ``rollout_plan`` turns it into
a list of plan segments for ``expert.PlanRunner``. Faults before the grasp (pushing the
distractor, going for the wrong object, hesitating, a missed grasp, an idle pause) cost time but
not the outcome; the *outcome fault* decides how the episode tends to end:

- ``clean``: carry and place as the expert would (success expected);
- ``drop``: open the gripper during transport; then regrasp and finish (``recovery``), carry on
  empty-handed, or give up;
- ``misplace``: put the target down beside the goal; sometimes regrasp and place it right;
- ``give_up``: stop early with partial progress: at the object with open fingers, after the lift,
  midway to the goal, or holding the object above the goal.

The simulator decides the final label; these are intentions. Positions are metres, world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim_eval.maniskill.ee_control import GRIPPER_CLOSED, GRIPPER_OPEN
from sim_eval.maniskill.episode_config import EpisodeConfig
from sim_eval.maniskill.objects import SHAPES
from sim_eval.maniskill.plan import (
    SAFE_Z,
    Grip,
    Idle,
    Move,
    Segment,
    Stop,
    pick_segments,
    place_segments,
)

FAULT_TYPES: tuple[str, ...] = (
    "push_other",
    "wrong_object_attempt",
    "hesitation",
    "missed_grasp",
    "idle",
    "drop",
    "misplace",
    "give_up",
    "recovery",
)
OUTCOMES = ("clean", "drop", "misplace", "give_up")
OUTCOME_WEIGHTS = (0.35, 0.30, 0.20, 0.15)
GIVE_UP_STAGES = ("at_object", "after_lift", "mid_transport", "above_goal")
# Chance that each pre-grasp fault appears in a rollout.
PRE_GRASP_RATES = {
    "push_other": 0.30,
    "wrong_object_attempt": 0.25,
    "hesitation": 0.25,
    "missed_grasp": 0.35,
    "idle": 0.35,
}
RECOVER_RATE = {"drop": 0.5, "misplace": 0.4}


@dataclass(frozen=True)
class FaultPlan:
    """Which faults a rollout contains, and their parameters.

    ``push_dist``: how far (m) the hand sweeps past the distractor's centre. ``wrong_object``:
    "hover" (descend over the distractor, then leave) or "grasp" (lift it and put it back).
    ``hesitation``: "descend" (stop halfway down to the target and back off) or "transport"
    (stop midway to the goal and back up). ``missed_grasp``: "high" (close above the target by
    ``missed_height`` m) or "offset" (close beside it, ``missed_offset`` m along the gripper x
    axis). ``idle_steps`` still frames are inserted at fraction ``idle_at`` of the plan.
    ``outcome`` is one of ``OUTCOMES``; ``transport_frac`` is where along the carry a drop or a
    hesitation happens; ``drop_z`` the TCP height of a drop; ``misplace_dist`` how far from the
    goal centre a misplaced object is put; ``recover`` whether a drop / misplace is repaired;
    ``after_drop`` ("continue" | "give_up") what an unrepaired drop does next.
    """

    push_other: bool = False
    push_dist: float = 0.05
    wrong_object: str | None = None
    hesitation: str | None = None
    missed_grasp: str | None = None
    missed_height: float = 0.04
    missed_offset: float = 0.055
    idle_steps: int = 0
    idle_at: float = 0.5
    outcome: str = "clean"
    transport_frac: float = 0.5
    drop_z: float = SAFE_Z
    misplace_dist: float = 0.07
    recover: bool = False
    after_drop: str = "continue"
    give_up_stage: str = "after_lift"

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome {self.outcome!r} is not one of {OUTCOMES}")
        if self.give_up_stage not in GIVE_UP_STAGES:
            raise ValueError(f"give_up_stage {self.give_up_stage!r} is not one of {GIVE_UP_STAGES}")

    @property
    def names(self) -> tuple[str, ...]:
        """Fault tags in ``FAULT_TYPES`` order (``recovery`` marks a repaired miss, drop or misplace)."""
        present = {
            "push_other": self.push_other,
            "wrong_object_attempt": self.wrong_object is not None,
            "hesitation": self.hesitation is not None,
            "missed_grasp": self.missed_grasp is not None,
            "idle": self.idle_steps > 0,
            "drop": self.outcome == "drop",
            "misplace": self.outcome == "misplace",
            "give_up": self.outcome == "give_up"
            or (self.outcome == "drop" and not self.recover and self.after_drop == "give_up"),
            "recovery": self.missed_grasp is not None
            or (self.outcome in ("drop", "misplace") and self.recover),
        }
        return tuple(name for name in FAULT_TYPES if present[name])


def sample_fault_plan(rng: np.random.Generator) -> FaultPlan:
    """Draw a fault plan with at least one fault."""
    on = {name: bool(rng.random() < p) for name, p in PRE_GRASP_RATES.items()}
    outcome = str(rng.choice(OUTCOMES, p=OUTCOME_WEIGHTS))
    if outcome == "clean" and not any(on.values()):
        on[str(rng.choice(sorted(PRE_GRASP_RATES)))] = True
    hesitation = None
    if on["hesitation"]:
        hesitation = (
            str(rng.choice(["descend", "transport"])) if outcome in ("clean", "misplace") else "descend"
        )
    return FaultPlan(
        push_other=on["push_other"],
        push_dist=float(rng.uniform(0.03, 0.06)),
        wrong_object=str(rng.choice(["hover", "grasp"])) if on["wrong_object_attempt"] else None,
        hesitation=hesitation,
        missed_grasp=str(rng.choice(["high", "offset"])) if on["missed_grasp"] else None,
        missed_height=float(rng.uniform(0.035, 0.05)),
        missed_offset=float(rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.06)),
        idle_steps=int(rng.integers(5, 16)) if on["idle"] else 0,
        idle_at=float(rng.uniform(0.1, 0.9)),
        outcome=outcome,
        transport_frac=float(rng.uniform(0.3, 0.7)),
        drop_z=float(rng.uniform(0.07, SAFE_Z)),
        misplace_dist=float(rng.uniform(0.065, 0.09)),
        recover=bool(rng.random() < RECOVER_RATE.get(outcome, 0.0)),
        after_drop=str(rng.choice(["continue", "give_up"])),
        give_up_stage=str(rng.choice(GIVE_UP_STAGES)),
    )


# ---------------------------------------------------------------------------- segment builders
def _score(points: list[np.ndarray], avoid_xy: list[np.ndarray]) -> float:
    """Smallest distance from any point to any avoided point, minus a penalty off the work area."""
    score = min(np.linalg.norm(p - a) for p in points for a in avoid_xy)
    return score - sum(max(0.0, abs(p[1]) - 0.2) + max(0.0, abs(p[0]) - 0.15) for p in points)


def _directions(n: int = 16) -> list[np.ndarray]:
    return [np.array([np.cos(a), np.sin(a)]) for a in np.linspace(0, 2 * np.pi, n, endpoint=False)]


def _away(from_xy: np.ndarray, avoid_xy: list[np.ndarray], reach: float = 0.08) -> np.ndarray:
    """Unit xy direction that keeps ``from_xy + reach * u`` furthest from ``avoid_xy``."""
    return max(_directions(), key=lambda u: _score([from_xy + reach * u], avoid_xy))


def _push_segments(cfg: EpisodeConfig, plan: FaultPlan) -> list[Segment]:
    other = np.asarray(cfg.other_xy)
    avoid = [np.asarray(cfg.target_xy), np.asarray(cfg.goal_xy)]
    back = 0.06
    # The hand comes down ``back`` m before the distractor and sweeps ``push_dist`` past its centre:
    # both ends must stay clear of the target and the goal.
    u = max(_directions(), key=lambda d: _score([other - back * d, other + plan.push_dist * d], avoid))
    z = max(1.2 * SHAPES[cfg.other_shape].rest_z, 0.02)  # a bit above the distractor's middle
    start, end = other - back * u, other + plan.push_dist * u
    return [
        Move("push_approach", "world", (start[0], start[1], SAFE_Z), gripper=GRIPPER_CLOSED, tol=0.015),
        Move("push_descend", "world", (start[0], start[1], z), gripper=GRIPPER_CLOSED, tol=0.006, speed=0.04),
        Move(
            "push", "world", (end[0], end[1], z), gripper=GRIPPER_CLOSED, tol=0.006, speed=0.03, max_steps=15
        ),
        Move("push_lift", "start", z=SAFE_Z, gripper=GRIPPER_CLOSED, tol=0.015),
    ]


def _wrong_object_segments(variant: str) -> list[Segment]:
    segs: list[Segment] = [Move("wrong_approach", "other", z=SAFE_Z, yaw="other", tol=0.012)]
    if variant == "hover":
        return segs + [
            Move("wrong_descend", "other", (0.0, 0.0, 0.05), yaw="other", tol=0.008, speed=0.04),
            Idle("wrong_hover", 3),
            Move("wrong_leave", "start", z=SAFE_Z, tol=0.015),
        ]
    return segs + [
        Move("wrong_descend", "other", yaw="other", tol=0.004, speed=0.04, max_steps=20),
        Grip("wrong_close", GRIPPER_CLOSED, steps=5),
        Move("wrong_lift", "start", (0.0, 0.0, 0.05), gripper=GRIPPER_CLOSED, tol=0.008),
        Idle("wrong_hold", 2),
        Move("wrong_lower", "start", (0.0, 0.0, -0.045), gripper=GRIPPER_CLOSED, tol=0.006, speed=0.03),
        Grip("wrong_release", GRIPPER_OPEN, steps=4),
        Move("wrong_leave", "start", z=SAFE_Z, tol=0.015),
    ]


def _hesitate_descend() -> list[Segment]:
    return [
        Move("hesitate_approach", "target", z=SAFE_Z, yaw="target", tol=0.012),
        Move("hesitate_descend", "target", (0.0, 0.0, 0.07), yaw="target", tol=0.01, speed=0.04),
        Idle("hesitate_pause", 2),
        Move("hesitate_back", "target", z=SAFE_Z + 0.03, yaw="target", tol=0.012),
    ]


def _missed_grasp(plan: FaultPlan) -> list[Segment]:
    """Close on air (too high, or beside the target), lift a little, open: then the real pick."""
    dx = plan.missed_offset if plan.missed_grasp == "offset" else 0.0
    dz = plan.missed_height if plan.missed_grasp == "high" else 0.0
    aim = dict(anchor="target", offset_frame="gripper", yaw="target")
    return [
        Move("miss_approach", offset=(dx, 0.0, 0.0), z=SAFE_Z, tol=0.012, **aim),
        Move("miss_descend", offset=(dx, 0.0, dz), tol=0.006, speed=0.04, max_steps=20, **aim),
        Grip("miss_close", GRIPPER_CLOSED, steps=4),
        Move("miss_lift", "start", (0.0, 0.0, 0.05), gripper=GRIPPER_CLOSED, tol=0.01),
        Grip("miss_open", GRIPPER_OPEN, steps=3),
    ]


def _toward(cfg: EpisodeConfig, frac: float, z: float, label: str, gripper: float) -> Move:
    """A carry move to ``frac`` of the way from the target's start to the goal, at height z."""
    t, g = np.asarray(cfg.target_xy), np.asarray(cfg.goal_xy)
    p = t + frac * (g - t)
    return Move(label, "world", (p[0], p[1], z), gripper=gripper, tol=0.012)


def _misplace_offset(cfg: EpisodeConfig, dist: float) -> tuple[float, float]:
    g = np.asarray(cfg.goal_xy)
    u = _away(g, [np.asarray(cfg.other_xy)])
    return float(u[0] * dist), float(u[1] * dist)


def _outcome_segments(cfg: EpisodeConfig, plan: FaultPlan) -> list[Segment]:
    frac = plan.transport_frac
    if plan.outcome == "clean":
        return place_segments()
    if plan.outcome == "misplace":
        segs = place_segments(_misplace_offset(cfg, plan.misplace_dist))
        if plan.recover:
            segs += pick_segments("regrasp_") + place_segments(label_prefix="replace_")
        return segs
    if plan.outcome == "drop":
        segs: list[Segment] = [
            _toward(cfg, frac, SAFE_Z, "transport", GRIPPER_CLOSED),
            Move("drop_lower", "start", z=plan.drop_z, gripper=GRIPPER_CLOSED, tol=0.01),
            Grip("drop", GRIPPER_OPEN, steps=3),
            Idle("drop_watch", 4),
        ]
        if plan.recover:
            return segs + pick_segments("regrasp_") + place_segments(label_prefix="replace_")
        if plan.after_drop == "continue":
            return (
                segs
                + [Move("empty_lift", "start", z=SAFE_Z, tol=0.015)]
                + place_segments(label_prefix="empty_")
            )
        return segs + [Idle("give_up_pause", 3), Stop("give_up")]
    # give_up
    stage = plan.give_up_stage
    if stage == "after_lift":
        return [Idle("give_up_pause", 3), Stop("give_up")]
    if stage == "mid_transport":
        return [
            _toward(cfg, frac, SAFE_Z, "transport", GRIPPER_CLOSED),
            Idle("give_up_pause", 4),
            Stop("give_up"),
        ]
    return [place_segments()[0], Idle("give_up_pause", 4), Stop("give_up")]  # above_goal


def rollout_plan(cfg: EpisodeConfig, plan: FaultPlan) -> list[Segment]:
    """The motion plan of a fault-injected rollout for the episode ``cfg``."""
    segs: list[Segment] = []
    if plan.push_other:
        segs += _push_segments(cfg, plan)
    if plan.wrong_object is not None:
        segs += _wrong_object_segments(plan.wrong_object)
    if plan.hesitation == "descend":
        segs += _hesitate_descend()
    if plan.outcome == "give_up" and plan.give_up_stage == "at_object":
        segs += [*pick_segments()[:2], Idle("give_up_pause", 4), Stop("give_up")]
        return _insert_idle(segs, plan)
    if plan.missed_grasp is not None:
        segs += _missed_grasp(plan)
    segs += pick_segments()
    if plan.hesitation == "transport":
        segs += [
            _toward(cfg, plan.transport_frac, SAFE_Z, "hesitate_transport", GRIPPER_CLOSED),
            Idle("hesitate_pause", 3),
            _toward(cfg, plan.transport_frac * 0.4, SAFE_Z + 0.02, "hesitate_back", GRIPPER_CLOSED),
        ]
    segs += _outcome_segments(cfg, plan)
    return _insert_idle(segs, plan)


def _insert_idle(segs: list[Segment], plan: FaultPlan) -> list[Segment]:
    if plan.idle_steps <= 0:
        return segs
    end = next((i for i, s in enumerate(segs) if isinstance(s, Stop)), len(segs))
    at = 1 + int(round(plan.idle_at * max(end - 1, 0)))
    return segs[:at] + [Idle("idle", plan.idle_steps)] + segs[at:]
