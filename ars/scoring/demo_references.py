"""``curation.scorer.params.references=from_demos``: ARS's visual references drawn from the run's demo set.

The paper's real-robot references (``app:realrobot-details``, "Visual references") are single images with
a brief description and no numerical progress. On a lab's own data the demonstrations are the one source
of such images that needs no hand work: from each of the first ``n`` demo episodes (dataset order, so the
choice is a pure function of the data) this takes the scorer camera's frame half-way through ("the task
under way") and the last frame ("the task complete"), both positive, and writes them as PNG files with a
references YAML (``ars/agent/references.py``) under ``<cache_dir>/references/<hash>/``, keyed on the
episodes' fingerprints, so reruns reuse the same files and the score cache keeps its keys. A
hand-written references file (adding a negative example, as the paper does) replaces it by path.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import yaml

from ars.common import atomic
from ars.common.config import ConfigError

SENTINEL = "from_demos"
EPISODES = 1  # demo episodes drawn from


def wanted(params: dict) -> bool:
    return params.get("references") == SENTINEL


def write(catalog: Any, keys: list, cache_dir: Path, camera: str, n: int = EPISODES) -> Path:
    """The references YAML for the first ``n`` demo episodes among ``keys``; ConfigError without demos."""
    demos = [k for k in keys if catalog.source_of(k) == "demo"][:n]
    if not demos:
        raise ConfigError(
            f"curation.scorer.params.references={SENTINEL} draws references from the demo set, but no "
            "dataset has source demo: add dataset.demos=ROOT, or give a references file "
            "(layout: ars/agent/references.py)"
        )
    prints = [catalog.part(k).episode_fingerprint(k.local_index) for k in demos]
    digest = hashlib.sha256("|".join([camera, *prints]).encode()).hexdigest()[:16]
    folder = Path(cache_dir) / "references" / digest
    path = folder / "references.yaml"
    if path.is_file():
        return path
    from PIL import Image

    entries = []
    for k in demos:
        t = catalog.open(k)
        last = t.last_frame
        for frame, what in ((last // 2, "under way"), (last, "complete")):
            image = t.frames_at([frame])[0]
            name = f"{k.dataset}_{k.local_index:06d}_{frame:06d}.png"
            atomic.write_bytes_with(
                folder / name, lambda p, im=image: Image.fromarray(im).save(p, format="PNG")
            )
            entries.append(
                {
                    "kind": "image",
                    "path": name,
                    "label": "positive",
                    "text": f"A demonstration of '{t.instruction}', the task {what} ({frame}/{last}).",
                }
            )
    atomic.write_text(path, yaml.safe_dump({"references": entries}, sort_keys=False))
    return path
