"""Randomised scene appearance for the semantic-mismatch benchmark (`app:semantic-mismatch-details`):
table and floor appearance, lighting and a jittered camera. ``sample_appearance`` is pure;
``apply_appearance`` changes a live ArsPickPlace env (materials, lights, the ``main`` camera's pose) and can
be called before every episode without rebuilding the scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

# Plain surface colours (RGBA, 0..1) besides the table's own wood texture (None).
TABLE_COLOURS = (
    None,
    (0.55, 0.55, 0.58, 1.0),
    (0.80, 0.78, 0.70, 1.0),
    (0.30, 0.45, 0.35, 1.0),
    (0.42, 0.30, 0.22, 1.0),
    (0.25, 0.30, 0.45, 1.0),
)
FLOOR_COLOURS = (
    None,
    (0.35, 0.35, 0.35, 1.0),
    (0.60, 0.55, 0.45, 1.0),
    (0.20, 0.25, 0.30, 1.0),
    (0.50, 0.30, 0.25, 1.0),
)
CAMERA_JITTER = 0.025  # metres, per axis, on the camera's eye and on the point it looks at


@dataclass(frozen=True)
class Appearance:
    """One episode's look. Colours are RGBA in 0..1 (None keeps the scene's texture); ``ambient`` is the
    ambient light level; ``light`` scales the directional lights' RGB; ``eye``/``target`` are the camera
    position and look-at point (m, world frame)."""

    table: tuple[float, float, float, float] | None
    floor: tuple[float, float, float, float] | None
    ambient: float
    light: tuple[float, float, float]
    eye: tuple[float, float, float]
    target: tuple[float, float, float]


def sample_appearance(
    rng: np.random.Generator, eye: tuple[float, float, float], target: tuple[float, float, float]
) -> Appearance:
    """Draw an appearance around the default camera ``eye``/``target`` (pure)."""
    warmth = rng.uniform(-0.15, 0.15)
    level = rng.uniform(0.6, 1.3)
    return Appearance(
        table=TABLE_COLOURS[int(rng.integers(len(TABLE_COLOURS)))],
        floor=FLOOR_COLOURS[int(rng.integers(len(FLOOR_COLOURS)))],
        ambient=float(rng.uniform(0.15, 0.45)),
        light=(float(level * (1 + warmth)), float(level), float(level * (1 - warmth))),
        eye=tuple(float(x) for x in np.asarray(eye) + rng.uniform(-CAMERA_JITTER, CAMERA_JITTER, 3)),
        target=tuple(float(x) for x in np.asarray(target) + rng.uniform(-CAMERA_JITTER, CAMERA_JITTER, 3)),
    )


def _materials(actor: Any) -> list[Any]:
    import sapien

    out = []
    for entity in actor._objs:
        body = entity.find_component_by_type(sapien.render.RenderBodyComponent)
        if body is None:
            continue
        for shape in body.render_shapes:
            out += [p.material for p in shape.parts] if hasattr(shape, "parts") else [shape.material]
    return out


def _paint(actor: Any, rgba: tuple | None, saved: dict) -> None:
    for i, m in enumerate(_materials(actor)):
        key = (id(actor), i)
        if key not in saved:
            saved[key] = (m.base_color_texture, list(m.base_color))
        texture, colour = saved[key]
        if rgba is None:
            m.set_base_color_texture(texture)
            m.set_base_color(colour)
        else:
            m.set_base_color_texture(None)
            m.set_base_color(list(rgba))


def apply_appearance(env: Any, a: Appearance) -> None:
    """Set table and floor materials, lights and the ``main`` camera pose of an ArsPickPlace env."""
    import sapien
    from mani_skill.utils import sapien_utils

    u = env.unwrapped
    saved = u.__dict__.setdefault("_appearance_saved", {})
    _paint(u.table_scene.table, a.table, saved)
    _paint(u.table_scene.ground, a.floor, saved)
    sub = u.scene.sub_scenes[0]
    sub.ambient_light = [a.ambient] * 3
    for entity in sub.entities:
        for c in entity.components:
            if isinstance(c, sapien.render.RenderDirectionalLightComponent):
                c.color = list(a.light)
    pose = sapien_utils.look_at(eye=list(a.eye), target=list(a.target))
    u.scene.sensors["main"].camera.set_local_pose(pose.sp)
