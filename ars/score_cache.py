"""Score cache: one JSON file per episode, keyed on everything that produced the score.

Layout: ``<root>/<scorer>/<key>/<dataset>_<episode:06d>.json`` where ``key`` hashes the scorer's
provenance and the dataset fingerprint; ``<root>/<scorer>/<key>/provenance.json`` says what the key
stands for. Changing any provenance field (model, prompt version, settings, dataset) changes the key,
so the episode is scored again; rerunning with the same settings never calls the scorer twice.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ars import atomic
from ars.scorers.base import EpisodeScore
from ars.trajectory import EpisodeKey


def cache_key(provenance: dict, dataset_fingerprint: str) -> str:
    blob = json.dumps({"provenance": provenance, "dataset": dataset_fingerprint}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


class ScoreCache:
    def __init__(self, root: Path, provenance: dict, dataset_fingerprint: str):
        self.provenance = provenance
        self.key = cache_key(provenance, dataset_fingerprint)
        self.dir = Path(root) / str(provenance.get("scorer", "scorer")) / self.key
        self._meta = {"provenance": provenance, "dataset_fingerprint": dataset_fingerprint}

    def path(self, key: EpisodeKey) -> Path:
        return self.dir / f"{key.dataset}_{key.local_index:06d}.json"

    def get(self, key: EpisodeKey) -> EpisodeScore | None:
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            return EpisodeScore.from_dict(json.loads(p.read_text()))
        except (json.JSONDecodeError, TypeError):
            return None  # unreadable entries are rescored and overwritten

    def put(self, key: EpisodeKey, score: EpisodeScore) -> None:
        if not (self.dir / "provenance.json").is_file():
            atomic.write_json(self.dir / "provenance.json", self._meta)
        atomic.write_json(self.path(key), score.to_dict())
