"""The behaviour mix of the curation benchmark: whole-episode scenarios of an imperfect policy (pure).

Unlike the demo's fault library (``faults.py``: every rollout carries at least one fault), this mix is
designed so that *which chunks a rule keeps* decides what a policy learns:

- ``clean``: the expert's pick and place;
- *undo and recover* (the episode still succeeds, so success-only BC keeps the detour): ``push_recover``
  (the hand leaves the target and sweeps the other object aside, then picks), ``drop_regrasp`` (opens
  mid-carry, then picks the object up again), ``wander`` (carries the object away from the goal, stops,
  comes back), ``misplace_regrasp`` (puts it down beside the goal, then picks and places it right);
- *outright failures*: ``wrong_object`` (picks the other object and puts it on the goal), ``drop_give_up``
  (drops it mid-carry and stops), ``give_up`` (stops at the object, after the lift or mid-carry).

A failed episode then waits in place until a length drawn from the range successful episodes have, so
episode length does not give the outcome away; the waiting frames are part of the fault. Every segment
that belongs to a fault has a label starting with ``FAULT_PREFIX``, so the recorded per-frame labels give
each episode's fault intervals (``fault_intervals``) and a chunk is *bad* when it overlaps one.
Positions are metres, world frame.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ars.common.errors import ArsError
from sim_eval.maniskill.ee_control import GRIPPER_CLOSED, GRIPPER_OPEN
from sim_eval.maniskill.episode_config import EpisodeConfig
from sim_eval.maniskill.faults import FaultPlan, _away, _misplace_offset, _push_segments, _toward
from sim_eval.maniskill.plan import (
    SAFE_Z,
    Grip,
    Idle,
    Move,
    Segment,
    Wait,
    expert_plan,
    pick_segments,
    place_segments,
)

FAULT_PREFIX = "fault_"
RECOVER = ("push_recover", "drop_regrasp", "wander", "misplace_regrasp")
FAIL = ("wrong_object", "drop_give_up", "give_up")
SCENARIOS: tuple[str, ...] = ("clean", *RECOVER, *FAIL)
# Default shares (sum 1): 50 % clean, 28 % undo-and-recover, 22 % outright failures. Designed on scratch
# evaluation states (neither bank): with 8 % wrong_object, vanilla BC reached 1/40 and success-only 5/40
# against privileged 17/40; without wrong_object vanilla grasped in 10 of 12 episodes instead of 4, so its
# share was lowered to 3 % to leave vanilla hurt but not broken.
DEFAULT_WEIGHTS: dict[str, float] = {
    "clean": 0.50,
    "push_recover": 0.08,
    "drop_regrasp": 0.08,
    "wander": 0.08,
    "misplace_regrasp": 0.04,
    "wrong_object": 0.03,
    "drop_give_up": 0.07,
    "give_up": 0.12,
}
# A failed episode waits until a length drawn uniformly from this range (control steps), so failures are as
# long as successes on average (measured: 49.1 vs 49.9 frames over 300 rollouts of a similar mix).
WAIT_UNTIL = (35, 65)


class FaultMixError(ArsError, ValueError):
    """Bad mix settings; the message names the scenario or weight."""


def check_weights(weights: dict[str, float]) -> dict[str, float]:
    """Weights normalised to sum 1; unknown scenario names or negative weights are a FaultMixError."""
    unknown = sorted(set(weights) - set(SCENARIOS))
    if unknown:
        raise FaultMixError(f"unknown scenario(s) {unknown}; known scenarios: {', '.join(SCENARIOS)}")
    w = {k: float(weights.get(k, 0.0)) for k in SCENARIOS}
    if any(not np.isfinite(v) or v < 0 for v in w.values()) or sum(w.values()) <= 0:
        raise FaultMixError(f"scenario weights must be finite, >= 0 and not all 0, got {weights}")
    total = sum(w.values())
    return {k: v / total for k, v in w.items()}


@dataclass(frozen=True)
class ScenarioPlan:
    """One episode's scenario and its drawn parameters (fractions of the carry, metres, steps)."""

    scenario: str
    carry_frac: float = 0.5  # where along the carry a drop / wander / give-up happens
    wander_dist: float = 0.12  # how far (m, xy) the wander goes, away from the goal
    pause: int = 8  # still steps at the far point of a wander / after a drop
    give_up_stage: str = "after_lift"  # at_object | after_lift | mid_transport
    wait_until: int = 80  # a failed episode waits until it has this many steps
    push_dist: float = 0.05
    misplace_dist: float = 0.07
    drop_z: float = 0.10

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise FaultMixError(f"scenario {self.scenario!r} is not one of {SCENARIOS}")

    @property
    def label(self) -> str:
        """What the episode's ``faults`` field records: the scenario ("" for clean)."""
        return "" if self.scenario == "clean" else self.scenario


def sample_scenario(
    rng: np.random.Generator,
    weights: dict[str, float] | None = None,
    wait_until: tuple[int, int] = WAIT_UNTIL,
) -> ScenarioPlan:
    """Draw one episode's scenario (by ``weights``, default ``DEFAULT_WEIGHTS``) and its parameters."""
    w = check_weights(weights or DEFAULT_WEIGHTS)
    if not 0 < wait_until[0] <= wait_until[1]:
        raise FaultMixError(f"wait_until must be a range 0 < low <= high (steps), got {wait_until}")
    names = list(w)
    scenario = str(rng.choice(names, p=[w[n] for n in names]))
    return ScenarioPlan(
        scenario=scenario,
        carry_frac=float(rng.uniform(0.3, 0.7)),
        wander_dist=float(rng.uniform(0.08, 0.14)),
        pause=int(rng.integers(4, 13)),
        give_up_stage=str(rng.choice(["at_object", "after_lift", "mid_transport"])),
        wait_until=int(rng.integers(wait_until[0], wait_until[1] + 1)),
        push_dist=float(rng.uniform(0.03, 0.06)),
        misplace_dist=float(rng.uniform(0.065, 0.09)),
        drop_z=float(rng.uniform(0.07, SAFE_Z)),
    )


def _fault(segs: list[Segment]) -> list[Segment]:
    """The same segments, labelled as a fault."""
    return [replace(s, label=FAULT_PREFIX + s.label) for s in segs]


def _wait(plan: ScenarioPlan) -> list[Segment]:
    return [Wait(FAULT_PREFIX + "wait", plan.wait_until)]


def _wander(cfg: EpisodeConfig, plan: ScenarioPlan) -> list[Segment]:
    start = np.asarray(cfg.target_xy)
    away = _away(start, [np.asarray(cfg.goal_xy), np.asarray(cfg.other_xy)], reach=plan.wander_dist)
    p = start + plan.wander_dist * away
    p = np.clip(p, [-0.15, -0.22], [0.15, 0.22])
    return [
        Move(FAULT_PREFIX + "wander", "world", (p[0], p[1], SAFE_Z), gripper=GRIPPER_CLOSED, tol=0.015),
        Idle(FAULT_PREFIX + "wander_pause", plan.pause),
    ]


def _drop(cfg: EpisodeConfig, plan: ScenarioPlan) -> list[Segment]:
    return [
        _toward(cfg, plan.carry_frac, SAFE_Z, "transport", GRIPPER_CLOSED),
        Move(FAULT_PREFIX + "drop_lower", "start", z=plan.drop_z, gripper=GRIPPER_CLOSED, tol=0.01),
        Grip(FAULT_PREFIX + "drop", GRIPPER_OPEN, steps=3),
        Idle(FAULT_PREFIX + "drop_watch", plan.pause),
    ]


def _wrong_object(cfg: EpisodeConfig) -> list[Segment]:
    g = np.asarray(cfg.goal_xy)
    return _fault(
        [
            Move("wrong_approach", "other", z=SAFE_Z, yaw="other", tol=0.012),
            Move("wrong_descend", "other", yaw="other", tol=0.004, speed=0.04, max_steps=20),
            Grip("wrong_close", GRIPPER_CLOSED, steps=5),
            Move("wrong_lift", "start", z=SAFE_Z, gripper=GRIPPER_CLOSED, tol=0.015),
            Move("wrong_carry", "world", (g[0], g[1], SAFE_Z), gripper=GRIPPER_CLOSED, tol=0.015),
            Move("wrong_lower", "start", z=0.06, gripper=GRIPPER_CLOSED, tol=0.01, speed=0.04),
            Grip("wrong_release", GRIPPER_OPEN, steps=4),
            Move("wrong_retreat", "start", z=SAFE_Z, tol=0.02, max_steps=10),
        ]
    )


def scenario_segments(cfg: EpisodeConfig, plan: ScenarioPlan) -> list[Segment]:
    """The motion plan of one benchmark behaviour episode."""
    s = plan.scenario
    if s == "clean":
        return expert_plan()
    pick, place = pick_segments(), place_segments()
    redo = [*pick_segments("regrasp_"), *place_segments(label_prefix="replace_")]
    if s == "push_recover":
        push = _push_segments(cfg, FaultPlan(push_other=True, push_dist=plan.push_dist))
        return [pick[0], *_fault(push), *pick, *place]
    if s == "drop_regrasp":
        return [
            *pick,
            *_drop(cfg, plan),
            *pick_segments("regrasp_"),
            *place_segments(label_prefix="replace_"),
        ]
    if s == "wander":
        return [*pick, *_wander(cfg, plan), *place]
    if s == "misplace_regrasp":
        wrong = _fault(place_segments(_misplace_offset(cfg, plan.misplace_dist), label_prefix="misplace_"))
        return [*pick, *wrong, *redo]
    if s == "wrong_object":
        return [*_wrong_object(cfg), *_wait(plan)]
    if s == "drop_give_up":
        return [*pick, *_drop(cfg, plan), *_wait(plan)]
    # give_up
    if plan.give_up_stage == "at_object":
        return [*pick[:2], *_wait(plan)]
    if plan.give_up_stage == "after_lift":
        return [*pick, *_wait(plan)]
    return [*pick, _toward(cfg, plan.carry_frac, SAFE_Z, "transport", GRIPPER_CLOSED), *_wait(plan)]


def fault_intervals(labels: list[str] | np.ndarray) -> list[tuple[int, int]]:
    """Inclusive frame intervals ``[start, end]`` whose per-frame segment label is a fault's."""
    out: list[tuple[int, int]] = []
    start = None
    for k, lab in enumerate(list(labels) + [""]):
        bad = str(lab).startswith(FAULT_PREFIX)
        if bad and start is None:
            start = k
        elif not bad and start is not None:
            out.append((start, k - 1))
            start = None
    return out


def bad_chunk_mask(starts: np.ndarray, horizon: int, intervals: list[tuple[int, int]]) -> np.ndarray:
    """For chunk starts t (N,), whether ``[t, t + H]`` overlaps any fault interval (bool (N,))."""
    t = np.asarray(starts, dtype=np.int64)
    bad = np.zeros(t.shape, dtype=bool)
    for a, b in intervals:
        bad |= (t <= b) & (t + horizon >= a)
    return bad
