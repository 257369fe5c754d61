"""Whether the Panda grasps each of several objects, in one pass (the costliest part of ``evaluate``).

ManiSkill's ``Panda.is_grasping(obj)`` asks PhysX for every contact of the scene once per finger and
rebuilds both fingers' poses as matrices on every call; ``evaluate()`` asks it for two objects at every
control step, which cost ~1 ms a call on one CPU core (more than the physics of a step). :func:`grasp_flags`
does the same arithmetic, the same torch operations on the same inputs in the same order (so the same
bits), with the contact list fetched once for all objects, the finger directions made once and only when
needed: a finger touching nothing has zero force, below the minimum, so the answer is False without
them. On the GPU simulator (batched contact queries), or for a robot with a test of its own, it defers to
``is_grasping`` itself.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from mani_skill.agents.robots import Panda
from mani_skill.utils import common, sapien_utils

MIN_FORCE = 0.5  # N: Panda.is_grasping's defaults
MAX_ANGLE = 85  # degrees


def grasp_flags(agent: Any, scene: Any, objects: list[Any]) -> list[torch.Tensor]:
    """``[agent.is_grasping(o) for o in objects]``: one bool tensor (num_envs,) per object."""
    if scene.gpu_sim_enabled or type(agent).is_grasping is not Panda.is_grasping:
        return [agent.is_grasping(o) for o in objects]  # another robot's test, or batched GPU queries
    left, right = agent.finger1_link, agent.finger2_link
    contacts = scene.px.get_contacts()  # the contacts of the last simulation step
    dt = scene.px.timestep
    directions = None
    out = []
    for obj in objects:
        body = obj._bodies[0].entity
        li = sapien_utils.get_pairwise_contact_impulse(contacts, left._bodies[0].entity, body)
        ri = sapien_utils.get_pairwise_contact_impulse(contacts, right._bodies[0].entity, body)
        if not (np.any(li) and np.any(ri)):
            # a finger without contact has force 0 < MIN_FORCE, so is_grasping is False whatever the angle
            out.append(torch.zeros(1, dtype=torch.bool, device=agent.device))
            continue
        if directions is None:  # the directions that open the gripper
            directions = (
                left.pose.to_transformation_matrix()[..., :3, 1],
                -right.pose.to_transformation_matrix()[..., :3, 1],
            )
        ldirection, rdirection = directions
        l_forces = common.to_tensor(li)[None, :] / dt
        r_forces = common.to_tensor(ri)[None, :] / dt
        lforce = torch.linalg.norm(l_forces, axis=1)
        rforce = torch.linalg.norm(r_forces, axis=1)
        langle = common.compute_angle_between(ldirection, l_forces)
        rangle = common.compute_angle_between(rdirection, r_forces)
        lflag = torch.logical_and(lforce >= MIN_FORCE, torch.rad2deg(langle) <= MAX_ANGLE)
        rflag = torch.logical_and(rforce >= MIN_FORCE, torch.rad2deg(rangle) <= MAX_ANGLE)
        out.append(torch.logical_and(lflag, rflag))
    return out
