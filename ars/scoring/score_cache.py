"""Score cache: one JSON file per episode, keyed on everything that produced the score.

Layout: ``<root>/<scorer>/<key>/<dataset>/<episode:06d>-<fingerprint>.json``. ``key`` hashes the
scorer's provenance (model, endpoint, prompt version, settings, ...); ``provenance.json`` beside it says
what the key stands for. The episode fingerprint hashes the dataset's info and the episode's metadata
row, statistics included, so re-recorded or edited data is scored again. Rerunning with the same settings
never calls the scorer twice; adding episodes or datasets does not rescore the others.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ars.common import atomic
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory


def cache_key(provenance: dict) -> str:
    return hashlib.sha256(json.dumps(provenance, sort_keys=True, default=str).encode()).hexdigest()[:16]


class ScoreCache:
    """``input_digest(traj)`` (a scorer's, optional): what one episode's score depends on besides the
    provenance and the recorded data (ARS auditing candidates from a file: that episode's candidate
    curve); it becomes part of the episode's file name, so a changed input rescores that episode only."""

    def __init__(
        self, root: Path, provenance: dict, input_digest: Callable[[Trajectory], str | None] | None = None
    ):
        self.provenance = provenance
        self.key = cache_key(provenance)
        self.dir = Path(root) / str(provenance.get("scorer", "scorer")) / self.key
        self.input_digest = input_digest

    @classmethod
    def of(cls, root: Path, scorer: Any, **extra: Any) -> ScoreCache:
        """The cache of ``scorer`` (its provenance, with ``extra`` keys, and its ``input_digest``)."""
        return cls(root, {**scorer.provenance(), **extra}, getattr(scorer, "input_digest", None))

    def path(self, traj: Trajectory) -> Path:
        fp = traj.fingerprint or "nofp"
        extra = self.input_digest(traj) if self.input_digest is not None else None
        fp = f"{fp}-{extra}" if extra else fp
        return self.dir / traj.key.dataset / f"{traj.key.local_index:06d}-{fp}.json"

    def get(self, traj: Trajectory) -> EpisodeScore | None:
        p = self.path(traj)
        if not p.is_file():
            return None
        try:
            score = EpisodeScore.from_dict(json.loads(p.read_text()))
        except (json.JSONDecodeError, TypeError):
            return None  # an unreadable entry is rescored and overwritten
        score.episode_index = traj.key.index  # global indices depend on the config's dataset order
        return score

    def stamp(self, traj: Trajectory) -> int | None:
        """When the episode's entry was last written (ns), or None: tells whether another worker wrote it."""
        try:
            return self.path(traj).stat().st_mtime_ns
        except FileNotFoundError:
            return None

    def put(self, traj: Trajectory, score: EpisodeScore) -> None:
        if not (self.dir / "provenance.json").is_file():
            atomic.write_json(self.dir / "provenance.json", self.provenance)
        atomic.write_json(self.path(traj), score.to_dict())
