"""Per-frame goal geometry of a LIBERO task, in the layout of :mod:`ars.scorers.goal_progress`.

``GoalProbe(env)`` reads the task's goal predicates once (``env.parsed_problem["goal_state"]``, e.g.
``['in', 'alphabet_soup_1', 'basket_1_contain_region']``, ``['close', 'microwave_1']``) and ``measure()``
returns one row of ``MAX_GOALS * GOAL_WIDTH`` floats for the current simulator state. Regions follow
LIBERO's own predicates so that the geometry and the predicate agree:

* ``in OBJ SITE``: the site's axis-aligned box (``SiteObject.in_box``: half extents |R size|, world axes);
* ``on OBJ SITE``: the slab above the site's top face, in the site's frame (``SiteObject.under``: within
  the site's footprint, up to 10 cm above it);
* ``on OBJ OBJ``: within 3 cm horizontally of the support's origin, at or above it, up to 10 cm
  (``ObjectState.check_ontop``).

The scorer applies the downward tolerance (1 cm by default) to the region's lower face. Articulated goals
(``open``/``close``/``turnon``/``turnoff``) record the first joint's position and the range where the
object's own predicate holds (the object's named default range, extended to the joint limit on the side
where the predicate keeps holding). Any other relation is recorded as "predicate only".

``env`` is LIBERO's problem env (``LiberoEnv._env.env``, a robosuite ``ManipulationEnv``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ars.scorers.goal_progress import ARTICULATION, GOAL_WIDTH, MAX_GOALS, PLACEMENT, PREDICATE

ON_HEIGHT = 0.10  # metres above a support that still count as "on" (LIBERO's other_height)
ON_RADIUS = 0.03  # metres: LIBERO's horizontal tolerance for object-on-object
ARTICULATED = {
    "open": ("is_open", "default_open_ranges"),
    "close": ("is_close", "default_close_ranges"),
    "turnon": ("turn_on", "default_turnon_ranges"),
    "turnoff": ("turn_off", "default_turnoff_ranges"),
}


class GoalProbe:
    """Measures the goal blocks of one LIBERO task (build after ``reset``; call ``measure`` per frame)."""

    def __init__(self, env: Any):
        self.env = env
        self.goals = [[str(g[0]).lower(), *map(str, g[1:])] for g in _goal_list(env)]
        if len(self.goals) > MAX_GOALS:
            raise ValueError(f"task has {len(self.goals)} goals, more than the recorded {MAX_GOALS}")
        self._joint_targets = {i: self._joint_target(g) for i, g in enumerate(self.goals) if _is_joint(g)}

    # -- per frame -------------------------------------------------------------------------------
    def measure(self) -> np.ndarray:
        """(MAX_GOALS * GOAL_WIDTH,) float32 for the current simulator state."""
        out = np.zeros((MAX_GOALS, GOAL_WIDTH), np.float64)
        for i, g in enumerate(self.goals):
            out[i, 1] = float(bool(self.env._eval_predicate(g)))
            if i in self._joint_targets:
                out[i, 0] = ARTICULATION
                out[i, 2:6] = self._joint_row(i)
            elif g[0] in ("in", "on") and len(g) == 3:
                out[i, 0] = PLACEMENT
                out[i, 2:18] = self._placement_row(g[1], g[2], g[0])
            else:
                out[i, 0] = PREDICATE
        return out.reshape(-1).astype(np.float32)

    def replay(self, states: np.ndarray) -> np.ndarray:
        """Goal rows (N, MAX_GOALS * GOAL_WIDTH) for recorded flattened MuJoCo states (N, d); the env's
        state is changed (set each state, forward the model, measure)."""
        rows = []
        for s in np.asarray(states, np.float64):
            self.env.sim.set_state_from_flattened(s)
            self.env.sim.forward()
            rows.append(self.measure())
        return np.stack(rows)

    # -- placement -------------------------------------------------------------------------------
    def _placement_row(self, obj: str, target: str, relation: str) -> np.ndarray:
        env = self.env
        data = env.sim.data
        tcp = np.array(data.site_xpos[env.robots[0].eef_site_id])
        p = np.array(data.body_xpos[env.obj_body_id[obj]])
        if target in env.object_sites_dict:
            site = env.object_sites_dict[target]
            centre = np.array(data.get_site_xpos(target))
            mat = np.array(data.get_site_xmat(target))
            size = np.asarray(site.size, np.float64)
            if relation == "in":
                half = np.abs(mat @ size)
                local, lo, hi = p - centre, -half, half
            else:
                local = mat @ (p - centre)
                lo = np.array([-size[0], -size[1], size[2]])
                hi = np.array([size[0], size[1], size[2] + ON_HEIGHT])
        else:
            support = np.array(data.body_xpos[env.obj_body_id[target]])
            local = p - support
            lo = np.array([-ON_RADIUS, -ON_RADIUS, 0.0])
            hi = np.array([ON_RADIUS, ON_RADIUS, ON_HEIGHT])
        held = env._check_grasp(gripper=env.robots[0].gripper, object_geoms=env.get_object(obj))
        grasped = float(bool(held))
        return np.concatenate([tcp, p, local, lo, hi, [grasped]])

    # -- articulation ----------------------------------------------------------------------------
    def _articulated(self, name: str) -> tuple[Any, list[str]]:
        """(object whose predicate methods apply, its joint names) for an object or a site."""
        env = self.env
        if name in env.object_sites_dict:
            site = env.object_sites_dict[name]
            return env.get_object(site.parent_name), list(site.joints or [])
        obj = env.get_object(name)
        return obj, list(obj.joints)

    def _joint_target(self, goal: list[str]) -> tuple[str, float, float, float]:
        """(joint, target low, target high, joint span) of an articulated goal."""
        obj, joints = self._articulated(goal[1])
        if not joints:
            raise ValueError(f"goal {goal}: {goal[1]} has no joint")
        method, key = ARTICULATED[goal[0]]
        model = self.env.sim.model
        joint = joints[0]
        jlo, jhi = (float(x) for x in model.jnt_range[model.joint_name2id(joint)])
        a, b = (float(x) for x in obj.object_properties["articulation"][key])
        lo, hi = min(a, b), max(a, b)
        holds = getattr(obj, method)
        if holds(jhi):
            hi = max(hi, jhi)
        if holds(jlo):
            lo = min(lo, jlo)
        if method == "turn_on":  # the stove's predicate also sets its burner's look: restore it
            holds(self._qpos(joint))
        return joint, lo, hi, max(jhi - jlo, 0.0)

    def _qpos(self, joint: str) -> float:
        return float(self.env.sim.data.qpos[self.env.sim.model.get_joint_qpos_addr(joint)])

    def _joint_row(self, i: int) -> np.ndarray:
        joint, lo, hi, span = self._joint_targets[i]
        return np.array([self._qpos(joint), lo, hi, span])


def _is_joint(goal: list[str]) -> bool:
    return goal[0] in ARTICULATED and len(goal) == 2


def _goal_list(env: Any) -> list[list[Any]]:
    goal = env.parsed_problem["goal_state"]
    if goal and isinstance(goal[0], str) and goal[0].lower() == "and":
        goal = goal[1:]
    return [list(g) for g in goal]
