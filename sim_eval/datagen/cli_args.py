"""``key=value`` command-line parsing for the demo generator, and the checks every ManiSkill data generator
shares (:func:`check_generator_args`; pure; errors name the offending key)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ars.common.cli_args import Arg, ArgError, parse

__all__ = ["ArgError", "GenerateArgs", "check_generator_args", "parse_args"]

MIN_IMAGE_SIZE = 32
MAX_IMAGE_SIZE = 512


def check_generator_args(
    counts: dict[str, tuple[int, str]],
    seed: int,
    image_size: int,
    min_size: int = MIN_IMAGE_SIZE,
    max_size: int = MAX_IMAGE_SIZE,
) -> None:
    """Refuse a count below 1 (``counts``: {key: (value, what the key counts)}), a negative seed and an
    image size (square, pixels) that is odd or outside [min_size, max_size]; ArgError names the key."""
    for key, (value, what) in counts.items():
        if value < 1:
            raise ArgError(f"{key}={value}: need at least 1 {what}")
    if seed < 0:
        raise ArgError(f"seed={seed}: must be a non-negative integer")
    if not (min_size <= image_size <= max_size) or image_size % 2:
        raise ArgError(
            f"image_size={image_size}: must be an even number of pixels in [{min_size}, {max_size}]"
        )


@dataclass(frozen=True)
class GenerateArgs:
    out: Path
    demos: int = 20
    rollouts: int = 40
    seed: int = 0
    image_size: int = 128
    progress: bool = True

    def __post_init__(self) -> None:
        counts = {"demos": (self.demos, "demo episode"), "rollouts": (self.rollouts, "rollout episode")}
        check_generator_args(counts, self.seed, self.image_size)


SPEC = {
    "out": Arg(str, help="output directory, e.g. out=data/maniskill_demo"),
    "demos": Arg(int, 20, "number of clean expert demos"),
    "rollouts": Arg(int, 40, "number of fault-injected rollouts"),
    "seed": Arg(int, 0, "base seed"),
    "image_size": Arg(int, 128, "camera resolution in pixels (square)"),
    "progress": Arg(bool, True, "show a progress bar"),
}


def parse_args(argv: list[str]) -> GenerateArgs:
    """Parse ``["out=DIR", "demos=20", ...]``; raises ``ArgError`` with a one-line message."""
    values = parse(argv, SPEC)
    if not values["out"]:
        raise ArgError("out= needs a directory")
    values["out"] = Path(values["out"])
    return GenerateArgs(**values)
