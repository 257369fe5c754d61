"""Object catalogue of the ArsPickPlace scene: primitive shapes and colours (pure data, no simulator).

All sizes are metres. A shape rests on the table with its centre at ``rest_z`` above the table
surface (the table top is z = 0 in the world frame).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

ShapeKind = Literal["box", "cylinder", "sphere"]


@dataclass(frozen=True)
class ShapeSpec:
    """One graspable primitive.

    ``kind`` picks the collision primitive; ``half_size`` means (x, y, z) half extents for a box,
    (radius, radius, half height) for an upright cylinder and (radius, radius, radius) for a sphere.
    ``yaw_period`` is the rotation about z (radians) after which the footprint looks the same to a
    parallel gripper: pi/2 for a square box, pi for an oblong box, 0 when any yaw is as good (round).
    ``angular_damping`` (1/s) stands in for rolling resistance, which PhysX lacks: without it a
    released sphere rolls off the goal.
    """

    name: str
    kind: ShapeKind
    half_size: tuple[float, float, float]
    yaw_period: float
    angular_damping: float = 0.05

    @property
    def rest_z(self) -> float:
        """Centre height (m) when the shape stands on the table."""
        return self.half_size[2]

    @property
    def footprint_radius(self) -> float:
        """Radius (m) of a circle on the table that covers the shape at any yaw."""
        hx, hy, _ = self.half_size
        return (hx * hx + hy * hy) ** 0.5 if self.kind == "box" else hx


@dataclass(frozen=True)
class Colour:
    """A named RGBA colour, components in [0, 1]."""

    name: str
    rgba: tuple[float, float, float, float]


_HALF_PI = 1.5707963267948966
_PI = 3.141592653589793

SHAPES: dict[str, ShapeSpec] = {
    s.name: s
    for s in (
        ShapeSpec("cube", "box", (0.02, 0.02, 0.02), _HALF_PI),
        # An oblong block: the gripper closes across its short (x) side.
        ShapeSpec("block", "box", (0.016, 0.032, 0.02), _PI),
        ShapeSpec("cylinder", "cylinder", (0.018, 0.018, 0.03), 0.0),
        ShapeSpec("sphere", "sphere", (0.022, 0.022, 0.022), 0.0, angular_damping=20.0),
    )
}

# The semantic-mismatch benchmark's catalogue (`app:semantic-mismatch-details`): the demo shapes plus a
# tall cylinder, in the five colours: 25 object types with plain names a VLM can ground ("blue sphere").
BENCHMARK_SHAPES: dict[str, ShapeSpec] = {
    **SHAPES,
    "tall cylinder": ShapeSpec("tall cylinder", "cylinder", (0.016, 0.016, 0.045), 0.0),
}
CATALOGUES: dict[str, dict[str, ShapeSpec]] = {"demo": SHAPES, "benchmark": BENCHMARK_SHAPES}


def catalogue(name: str) -> dict[str, ShapeSpec]:
    """The shapes of a named catalogue; an unknown name raises with the known ones."""
    if name not in CATALOGUES:
        raise ValueError(f"unknown object catalogue {name!r}; known: {', '.join(sorted(CATALOGUES))}")
    return CATALOGUES[name]


COLOURS: dict[str, Colour] = {
    c.name: c
    for c in (
        Colour("red", (0.85, 0.12, 0.10, 1.0)),
        Colour("green", (0.15, 0.65, 0.20, 1.0)),
        Colour("blue", (0.15, 0.30, 0.90, 1.0)),
        Colour("yellow", (0.95, 0.82, 0.10, 1.0)),
        Colour("purple", (0.55, 0.20, 0.75, 1.0)),
    )
}

# The goal marker: a flat, visual-only disc with a dark rim, so it differs from every object colour.
GOAL_RIM_RGBA = (0.08, 0.08, 0.08, 1.0)
GOAL_FILL_RGBA = (0.96, 0.96, 0.96, 1.0)
GOAL_THICKNESS = 0.002


def object_name(colour: str, shape: str) -> str:
    """Human-readable name used in instructions and tables, e.g. ``"red cylinder"``."""
    return f"{colour} {shape}"
