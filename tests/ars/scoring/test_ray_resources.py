"""How many actors of a pool Ray can place at once (``ray_cluster.fitting_actors``): an actor Ray cannot
place would hold its work forever, so the pool is cut to what fits, and nothing fitting is named."""

from __future__ import annotations

import logging

import pytest

from ars.common.config import ConfigError
from ars.common.ray_cluster import fitting_actors


class Resources:
    """A stand-in for the ``ray`` module that answers ``cluster_resources`` only."""

    def __init__(self, **total: float) -> None:
        self.total = total

    def cluster_resources(self) -> dict[str, float]:
        return self.total


@pytest.mark.parametrize(
    ("total", "wanted", "cpus", "gpus", "n"),
    [
        ({"CPU": 16.0, "GPU": 2.0}, 16, 1, 0.125, 16),  # 8 actors per GPU, fractional requests
        ({"CPU": 16.0, "GPU": 2.0}, 16, 1, 0.25, 8),
        ({"CPU": 2.0}, 8, 1, 0, 2),
        ({"CPU": 2.0}, 2, 0, 0, 2),  # asks for nothing: as many as wanted
        ({"CPU": 2.0}, 0, 1, 0, 0),
    ],
)
def test_pool_is_cut_to_what_fits(total, wanted, cpus, gpus, n, caplog):
    with caplog.at_level(logging.WARNING):
        assert fitting_actors(Resources(**total), "eval", wanted, cpus, gpus) == n
    assert ("holds only" in caplog.text) == (n < wanted)
    if n < wanted:
        assert f"ray.eval.actors={wanted}" in caplog.text


def test_nothing_fits_names_the_keys():
    with pytest.raises(ConfigError, match=r"0 GPUs.*ray.scoring.num_gpus=1: lower them or add nodes"):
        fitting_actors(Resources(CPU=8.0), "scoring", 4, 1, 1)
