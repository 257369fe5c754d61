"""What each benchmark pair is, as a pure function of (seed, pair id, attempt): objects, placement,
appearance, and the two instructions. A discarded attempt (failed or unsafe expert) moves to the next
attempt's draw, so a pair's content depends only on the seed and how many attempts were discarded.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from sim_eval.maniskill.appearance import Appearance, sample_appearance
from sim_eval.maniskill.episode_config import EpisodeConfig, sample_episode_config
from sim_eval.maniskill.objects import BENCHMARK_SHAPES, COLOURS, object_name

N_OBJECT_TYPES = len(BENCHMARK_SHAPES) * len(COLOURS)  # 25


@dataclass(frozen=True)
class PairSpec:
    """One pair: the episode (target = the object the expert moves) and how the scene looks."""

    pair_id: int
    attempt: int
    reset_seed: int
    episode: EpisodeConfig
    appearance: Appearance

    @property
    def correct_instruction(self) -> str:
        return instruction(self.episode.target_name)

    @property
    def mismatch_instruction(self) -> str:
        """The same task naming the other visible object."""
        return instruction(self.episode.other_name)

    def row(self) -> dict:
        """The manifest facts of this pair (JSON-friendly)."""
        return {
            "pair_id": self.pair_id,
            "attempt": self.attempt,
            "reset_seed": self.reset_seed,
            "correct_instruction": self.correct_instruction,
            "mismatch_instruction": self.mismatch_instruction,
            "target_object": self.episode.target_name,
            "mismatch_object": self.episode.other_name,
            "appearance": asdict(self.appearance),
        }


def instruction(name: str) -> str:
    return f"pick up the {name} and place it on the target"


def pair_seed(seed: int, pair_id: int, attempt: int) -> int:
    state = np.random.SeedSequence([int(seed), 0x3157, int(pair_id), int(attempt)]).generate_state(1)
    return int(state[0] & 0x7FFFFFFF)


def pair_spec(
    seed: int, pair_id: int, attempt: int, eye: tuple[float, float, float], target: tuple[float, float, float]
) -> PairSpec:
    """The pair's draw; ``eye``/``target`` are the scene's default camera position and look-at point."""
    s = pair_seed(seed, pair_id, attempt)
    episode = sample_episode_config(s, shapes=BENCHMARK_SHAPES, stream=0xB37)
    appearance = sample_appearance(np.random.default_rng([s, 0xA99]), eye, target)
    return PairSpec(pair_id, attempt, s, episode, appearance)


def all_object_types() -> list[str]:
    """The 25 object names (colour + shape)."""
    return sorted(object_name(c, s) for s in BENCHMARK_SHAPES for c in COLOURS)
