"""``key=value`` command-line parsing for the demo generator (pure; errors name the offending key)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ars.common.cli_args import Arg, ArgError, parse

__all__ = ["ArgError", "GenerateArgs", "parse_args"]

MIN_IMAGE_SIZE = 32
MAX_IMAGE_SIZE = 512


@dataclass(frozen=True)
class GenerateArgs:
    out: Path
    demos: int = 20
    rollouts: int = 40
    seed: int = 0
    image_size: int = 128
    progress: bool = True

    def __post_init__(self) -> None:
        if self.demos < 1:
            raise ArgError(f"demos={self.demos}: need at least 1 demo episode")
        if self.rollouts < 1:
            raise ArgError(f"rollouts={self.rollouts}: need at least 1 rollout episode")
        if self.seed < 0:
            raise ArgError(f"seed={self.seed}: must be a non-negative integer")
        size = self.image_size
        if not (MIN_IMAGE_SIZE <= size <= MAX_IMAGE_SIZE) or size % 2:
            raise ArgError(
                f"image_size={size}: must be an even number of pixels in [{MIN_IMAGE_SIZE}, {MAX_IMAGE_SIZE}]"
            )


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
