"""The argument checks the ManiSkill data generators share: counts, seed and image size, each refused with
an ArgError naming the key (the limits are the caller's)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim_eval.datagen.benchmark_data import BenchmarkArgs
from sim_eval.datagen.cli_args import ArgError, GenerateArgs, check_generator_args


def test_limits_are_parameters():
    check_generator_args({"n": (1, "episode")}, 0, 16, min_size=16, max_size=16)
    with pytest.raises(ArgError, match=r"^image_size=64: must be an even number of pixels in \[16, 32\]$"):
        check_generator_args({}, 0, 64, min_size=16, max_size=32)
    with pytest.raises(ArgError, match=r"^n=0: need at least 1 episode$"):
        check_generator_args({"n": (0, "episode")}, 0, 64)
    with pytest.raises(ArgError, match=r"^seed=-1: must be a non-negative integer$"):
        check_generator_args({}, -1, 64)


@pytest.mark.parametrize(
    "make, key",
    [
        (lambda: BenchmarkArgs(Path("d"), dev=0), "dev=0"),
        (lambda: BenchmarkArgs(Path("d"), seed=-2), "seed=-2"),
        (lambda: BenchmarkArgs(Path("d"), image_size=33), "image_size=33"),
        (lambda: GenerateArgs(Path("d"), demos=0), "demos=0"),
        (lambda: GenerateArgs(Path("d"), image_size=514), "image_size=514"),
    ],
)
def test_both_generators_name_the_key(make, key):
    with pytest.raises(ArgError, match=key):
        make()
