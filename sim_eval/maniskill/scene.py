"""The ArsPickPlace-v1 ManiSkill task: pick the named object and put it on a goal disc.

Importing this module registers the task with ManiSkill (``gym.make("ArsPickPlace-v1", ...)``).
Only CPU simulation with one env is supported (``physx_cpu``, ``num_envs=1``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import sapien
import sapien.render
import torch
from mani_skill.agents.robots import Panda
from mani_skill.envs.sapien_env import BaseEnv
from mani_skill.sensors.camera import CameraConfig
from mani_skill.utils import sapien_utils
from mani_skill.utils.registration import register_env
from mani_skill.utils.scene_builder.table import TableSceneBuilder
from mani_skill.utils.structs.actor import Actor
from mani_skill.utils.structs.pose import Pose
from mani_skill.utils.structs.types import SimConfig

from sim_eval.maniskill import success as predicates
from sim_eval.maniskill.episode_config import GOAL_RADIUS, EpisodeConfig, sample_episode_config
from sim_eval.maniskill.features import FPS
from sim_eval.maniskill.grasp import grasp_flags
from sim_eval.maniskill.objects import (
    COLOURS,
    GOAL_FILL_RGBA,
    GOAL_RIM_RGBA,
    GOAL_THICKNESS,
    ShapeSpec,
)
from sim_eval.maniskill.objects import catalogue as catalogue_shapes

ENV_ID = "ArsPickPlace-v1"
MAX_EPISODE_STEPS = 200
SIM_FREQ = 100  # Hz physics
CONTROL_FREQ = FPS  # Hz: one recorded frame per action
CAMERA_EYE = (0.30, 0.26, 0.40)  # m, world frame: in front of the table, to the robot's left
CAMERA_TARGET = (-0.06, 0.0, 0.05)
CAMERA_FOV = 0.95  # rad, vertical
ROBOT_BASE_XYZ = (-0.615, 0.0, 0.0)

# Rotating SAPIEN's x-axis cylinder so that its axis is the actor's z axis.
_X_TO_Z = sapien.Pose(q=[np.sqrt(0.5), 0.0, -np.sqrt(0.5), 0.0])


def _yaw_quat(yaw: float) -> list[float]:
    """Quaternion (w, x, y, z) of a rotation by ``yaw`` radians about world z."""
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


def _add_shape(builder: Any, spec: ShapeSpec, material: sapien.render.RenderMaterial) -> None:
    if spec.kind == "box":
        builder.add_box_collision(half_size=spec.half_size)
        builder.add_box_visual(half_size=spec.half_size, material=material)
    elif spec.kind == "cylinder":
        r, _, h = spec.half_size
        builder.add_cylinder_collision(pose=_X_TO_Z, radius=r, half_length=h)
        builder.add_cylinder_visual(pose=_X_TO_Z, radius=r, half_length=h, material=material)
    elif spec.kind == "sphere":
        builder.add_sphere_collision(radius=spec.half_size[0])
        builder.add_sphere_visual(radius=spec.half_size[0], material=material)
    else:  # pragma: no cover - ShapeKind is closed
        raise ValueError(f"unknown shape kind {spec.kind!r}")


def _set_colour(actor: Actor, rgba: tuple[float, float, float, float]) -> None:
    for entity in actor._objs:
        body = entity.find_component_by_type(sapien.render.RenderBodyComponent)
        if body is None:  # a scene built without a renderer (render_backend="none")
            continue
        for shape in body.render_shapes:
            shape.material.set_base_color(list(rgba))


@register_env(ENV_ID, max_episode_steps=MAX_EPISODE_STEPS)
class ArsPickPlaceEnv(BaseEnv):
    """**Task Description:**
    A Panda arm on a table must pick up the object named in the instruction (the target) and put
    it down on a flat goal disc, then let go. A second object (the distractor) stands on the table
    too. The instruction reads e.g. "pick up the red cylinder and place it on the target".

    **Randomizations (all from the reset seed, see ``episode_config.sample_episode_config``):**
    - the target's and the distractor's shape (cube, block, cylinder, sphere) and colour (red,
      green, blue, yellow, purple); the two differ in shape, colour or both
    - their xy positions in [-0.10, 0.10] x [-0.17, 0.17] m, at least 0.10 m apart, and their
      rotation about z
    - the goal disc's centre in the same region, at least 0.12 m from the target and clear of the
      distractor
    - the robot's initial joint positions (Gaussian noise, std ``robot_init_qpos_noise`` rad)

    **Success Conditions:**
    - the target's centre is within ``goal_radius`` (0.04 m) of the goal centre in xy
    - the target rests on the table (centre at its rest height within 5 mm, speed < 0.05 m/s)
    - the robot is not grasping the target (it has been released)

    ``evaluate()`` also reports ``is_grasped`` (the target, by the Panda's fingers), ``is_placed``
    (the first two conditions) and ``is_other_grasped``.
    """

    SUPPORTED_ROBOTS = ["panda"]
    SUPPORTED_REWARD_MODES = ("sparse", "none")
    agent: Panda

    def __init__(
        self,
        *args: Any,
        robot_uids: str = "panda",
        robot_init_qpos_noise: float = 0.02,
        camera_size: int = 128,
        catalogue: str = "demo",
        **kwargs: Any,
    ) -> None:
        if kwargs.get("num_envs", 1) != 1:
            raise ValueError(
                f"{ENV_ID} runs one env per process (CPU physics); got num_envs={kwargs['num_envs']}"
            )
        self.robot_init_qpos_noise = robot_init_qpos_noise
        self.camera_size = int(camera_size)
        self.shapes = catalogue_shapes(catalogue)
        self.episode_config: EpisodeConfig | None = None
        self._materials: dict[str, sapien.render.RenderMaterial] = {}
        super().__init__(*args, robot_uids=robot_uids, **kwargs)

    # ------------------------------------------------------------------ configuration
    @property
    def _default_sim_config(self) -> SimConfig:
        return SimConfig(sim_freq=SIM_FREQ, control_freq=CONTROL_FREQ)

    @property
    def _default_sensor_configs(self) -> list[CameraConfig]:
        pose = sapien_utils.look_at(eye=list(CAMERA_EYE), target=list(CAMERA_TARGET))
        return [CameraConfig("main", pose, self.camera_size, self.camera_size, CAMERA_FOV, 0.01, 10.0)]

    @property
    def _default_human_render_camera_configs(self) -> CameraConfig:
        pose = sapien_utils.look_at(eye=list(CAMERA_EYE), target=list(CAMERA_TARGET))
        return CameraConfig("render_camera", pose, 256, 256, CAMERA_FOV, 0.01, 10.0)

    # ------------------------------------------------------------------ scene
    def _load_agent(self, options: dict) -> None:
        super()._load_agent(options, sapien.Pose(p=list(ROBOT_BASE_XYZ)))

    def _load_scene(self, options: dict) -> None:
        self.table_scene = TableSceneBuilder(self, robot_init_qpos_noise=self.robot_init_qpos_noise)
        self.table_scene.build()
        # Two actors per shape (target slot, distractor slot) so any pairing needs no rebuild;
        # colours are set per episode and unused actors are parked on the floor out of view.
        self._shape_actors: dict[tuple[str, int], Actor] = {}
        for i, (name, spec) in enumerate(sorted(self.shapes.items())):
            for slot in (0, 1):
                builder = self.scene.create_actor_builder()
                _add_shape(builder, spec, self._material(f"{name}_{slot}", (1.0, 1.0, 1.0, 1.0)))
                builder.initial_pose = sapien.Pose(p=self._park_position(i, slot, spec))
                actor = builder.build(name=f"{name.replace(' ', '_')}_{slot}")
                for body in actor._bodies:
                    body.set_angular_damping(spec.angular_damping)
                self._shape_actors[(name, slot)] = actor
        self.goal_marker = self._build_goal_marker()
        self.target = self._shape_actors[(sorted(self.shapes)[0], 0)]
        self.other = self._shape_actors[(sorted(self.shapes)[0], 1)]

    def _material(self, key: str, rgba: tuple[float, float, float, float]) -> sapien.render.RenderMaterial:
        """This env's render material ``key``, made once and reused by every rebuilt scene: making one
        costs ~17 ms (10 per scene), and every episode rebuilds the scene. The shape actors' colours are
        set per episode (``_set_colour``), so each actor keeps a material of its own."""
        m = self._materials.get(key)
        if m is None:
            m = self._materials[key] = sapien.render.RenderMaterial(base_color=list(rgba))
        else:  # as a new one: the last episode may have recoloured it
            m.set_base_color(list(rgba))
        return m

    def _park_position(self, index: int, slot: int, spec: ShapeSpec) -> list[float]:
        floor_z = -self.table_scene.table_height
        return [-1.2 - 0.2 * index, 1.0 + 0.2 * slot, floor_z + spec.rest_z]

    def _build_goal_marker(self) -> Actor:
        builder = self.scene.create_actor_builder()
        half = GOAL_THICKNESS / 2
        rim = self._material("goal_rim", GOAL_RIM_RGBA)
        fill = self._material("goal_fill", GOAL_FILL_RGBA)
        builder.add_cylinder_visual(pose=_X_TO_Z, radius=GOAL_RADIUS, half_length=half, material=rim)
        builder.add_cylinder_visual(
            pose=_X_TO_Z, radius=GOAL_RADIUS * 0.8, half_length=half + 1e-4, material=fill
        )
        builder.initial_pose = sapien.Pose(p=[0.0, 0.0, half])
        return builder.build_kinematic(name="goal_marker")

    def _initialize_episode(self, env_idx: torch.Tensor, options: dict) -> None:
        cfg = (options or {}).get("episode_config")  # an explicit EpisodeConfig, else from the seed
        if cfg is None:
            cfg = sample_episode_config(int(self._episode_seed[0]), shapes=self.shapes)
        unknown = {cfg.target_shape, cfg.other_shape} - set(self.shapes)
        if unknown:
            raise ValueError(f"{ENV_ID}: shapes {sorted(unknown)} are not in this env's catalogue")
        self.episode_config = cfg
        self.table_scene.initialize(env_idx)
        for i, (name, spec) in enumerate(sorted(self.shapes.items())):
            for slot in (0, 1):
                self._shape_actors[(name, slot)].set_pose(sapien.Pose(p=self._park_position(i, slot, spec)))
        self.target = self._shape_actors[(cfg.target_shape, 0)]
        self.other = self._shape_actors[(cfg.other_shape, 1)]
        self.target_spec = self.shapes[cfg.target_shape]
        self.other_spec = self.shapes[cfg.other_shape]
        _set_colour(self.target, COLOURS[cfg.target_colour].rgba)
        _set_colour(self.other, COLOURS[cfg.other_colour].rgba)
        self.target.set_pose(
            Pose.create_from_pq(p=[*cfg.target_xy, self.target_spec.rest_z], q=_yaw_quat(cfg.target_yaw))
        )
        self.other.set_pose(
            Pose.create_from_pq(p=[*cfg.other_xy, self.other_spec.rest_z], q=_yaw_quat(cfg.other_yaw))
        )
        self.goal_marker.set_pose(Pose.create_from_pq(p=[*cfg.goal_xy, GOAL_THICKNESS / 2]))

    # ------------------------------------------------------------------ task state
    @property
    def goal_pos(self) -> np.ndarray:
        """(3,) centre of the goal disc on the table surface (z = 0), metres."""
        cfg = self._require_config()
        return np.array([cfg.goal_xy[0], cfg.goal_xy[1], 0.0], dtype=np.float32)

    @property
    def goal_radius(self) -> float:
        return self._require_config().goal_radius

    @property
    def target_rest_z(self) -> float:
        """Centre height (m) of the target when it stands on the table."""
        return self.target_spec.rest_z

    def _require_config(self) -> EpisodeConfig:
        if self.episode_config is None:
            raise RuntimeError(f"{ENV_ID}: call reset() first")
        return self.episode_config

    def _bool_tensor(self, a: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.asarray(a, dtype=bool), device=self.device)

    def evaluate(self) -> dict[str, torch.Tensor]:
        cfg = self._require_config()
        pos = self.target.pose.p.cpu().numpy()
        speed = torch.linalg.norm(self.target.linear_velocity, dim=-1).cpu().numpy()
        is_placed = predicates.placed(pos, self.goal_pos, cfg.goal_radius, self.target_rest_z, speed)
        grasped, other_grasped = grasp_flags(self.agent, self.scene, [self.target, self.other])
        is_grasped = grasped.cpu().numpy()
        success = predicates.succeeded(is_placed, is_grasped)
        return {
            "success": self._bool_tensor(success),
            "is_grasped": self._bool_tensor(is_grasped),
            "is_placed": self._bool_tensor(is_placed),
            "is_other_grasped": other_grasped,
        }

    def _get_obs_extra(self, info: dict) -> dict[str, torch.Tensor]:
        obs = dict(
            tcp_pose=self.agent.tcp.pose.raw_pose,
            goal_pos=torch.as_tensor(self.goal_pos, device=self.device)[None],
            is_grasped=info["is_grasped"],
        )
        if "state" in self.obs_mode:
            obs.update(target_pose=self.target.pose.raw_pose, other_pose=self.other.pose.raw_pose)
        return obs


def make_env(image_size: int = 128, **kwargs: Any) -> gym.Env:
    """``ArsPickPlace-v1`` with the settings the expert and the recorder expect.

    State observations (the recorder renders the ``main`` camera itself), ``pd_ee_delta_pose``
    control, CPU physics and CPU (lavapipe) rendering.
    """
    options = dict(
        obs_mode="state",
        control_mode="pd_ee_delta_pose",
        sim_backend="physx_cpu",
        render_backend="cpu",
        camera_size=image_size,
    )
    options.update(kwargs)
    return gym.make(ENV_ID, **options)
