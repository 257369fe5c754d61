"""Episode configuration of ArsPickPlace as a pure function of the reset seed (no simulator).

Positions are metres in the world frame; the table top is z = 0 and the robot base stands at
x = -0.615, facing +x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim_eval.maniskill.objects import COLOURS, SHAPES, ShapeSpec, object_name

# Where objects and the goal may be placed (x range, y range), reachable from above by the Panda.
PLACEMENT_X = (-0.10, 0.10)
PLACEMENT_Y = (-0.17, 0.17)
GOAL_RADIUS = 0.04
MIN_OBJECT_GAP = 0.10  # centre distance target-other: open fingers (8 cm span) must fit beside either.
MIN_GOAL_TRAVEL = 0.12  # the target starts at least this far (xy) from the goal centre.
GOAL_CLEARANCE = 0.04  # extra free space between the goal rim and the other object's footprint.


@dataclass(frozen=True)
class EpisodeConfig:
    """Everything an episode's reset randomises, except the robot's joint noise.

    ``*_xy``: object centres on the table (m); ``*_yaw``: rotation about z (rad); ``goal_xy``: centre
    of the goal disc; ``goal_radius`` (m): the target's centre must end within it (xy distance).
    """

    seed: int
    target_shape: str
    target_colour: str
    other_shape: str
    other_colour: str
    target_xy: tuple[float, float]
    target_yaw: float
    other_xy: tuple[float, float]
    other_yaw: float
    goal_xy: tuple[float, float]
    goal_radius: float = GOAL_RADIUS

    @property
    def target_name(self) -> str:
        return object_name(self.target_colour, self.target_shape)

    @property
    def other_name(self) -> str:
        return object_name(self.other_colour, self.other_shape)

    @property
    def instruction(self) -> str:
        return f"pick up the {self.target_name} and place it on the target"


def _uniform_xy(rng: np.random.Generator) -> np.ndarray:
    return np.array([rng.uniform(*PLACEMENT_X), rng.uniform(*PLACEMENT_Y)])


def _pick_identities(
    rng: np.random.Generator, shapes_by_name: dict[str, ShapeSpec]
) -> tuple[str, str, str, str]:
    """Target and distractor differ in shape, colour or both, so the instruction names one object."""
    shapes, colours = sorted(shapes_by_name), sorted(COLOURS)
    t_shape, t_colour = str(rng.choice(shapes)), str(rng.choice(colours))
    mode = rng.integers(3)
    o_shape = t_shape if mode == 0 else str(rng.choice([s for s in shapes if s != t_shape]))
    o_colour = t_colour if mode == 1 else str(rng.choice([c for c in colours if c != t_colour]))
    return t_shape, t_colour, o_shape, o_colour


def sample_episode_config(
    seed: int, max_tries: int = 1000, shapes: dict[str, ShapeSpec] | None = None, stream: int = 0xA25
) -> EpisodeConfig:
    """Draw shapes (from ``shapes``, default the demo catalogue), colours and positions from ``seed``
    (same seed and stream, same episode)."""
    shapes = SHAPES if shapes is None else shapes
    rng = np.random.default_rng([int(seed), int(stream)])
    t_shape, t_colour, o_shape, o_colour = _pick_identities(rng, shapes)
    other_clear = GOAL_RADIUS + shapes[o_shape].footprint_radius + GOAL_CLEARANCE
    for _ in range(max_tries):
        target, other, goal = _uniform_xy(rng), _uniform_xy(rng), _uniform_xy(rng)
        if (
            np.linalg.norm(target - other) >= MIN_OBJECT_GAP
            and np.linalg.norm(goal - target) >= MIN_GOAL_TRAVEL
            and np.linalg.norm(goal - other) >= other_clear
        ):
            break
    else:  # pragma: no cover - the region is large enough that this never happens in practice
        raise RuntimeError(f"could not place objects for seed {seed} in {max_tries} tries")
    return EpisodeConfig(
        seed=int(seed),
        target_shape=t_shape,
        target_colour=t_colour,
        other_shape=o_shape,
        other_colour=o_colour,
        target_xy=(float(target[0]), float(target[1])),
        target_yaw=float(rng.uniform(-np.pi, np.pi)),
        other_xy=(float(other[0]), float(other[1])),
        other_yaw=float(rng.uniform(-np.pi, np.pi)),
        goal_xy=(float(goal[0]), float(goal[1])),
    )
