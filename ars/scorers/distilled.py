"""The distilled progress model as a scorer (``curation=distilled``, ``curation.scorer.params.model=<dir>``).

It scores an episode from what a real robot records: the run's camera (``dataset.camera``) and the state
the model was trained on, never ``privileged.*`` features. Progress is floats in [0, 1] at every original
frame; the per-frame uncertainty (the ensemble's spread) and its episode mean go in ``extra`` (the cascade
routes on the mean). The model folder is checked when the scorer is built (cheap: no torch); the weights
are loaded on the first episode. Train a model with ``python -m ars.distill``.
"""

from __future__ import annotations

import hashlib
import json
import threading
from pathlib import Path
from typing import Any

import numpy as np

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory

VERSION = "1"
HOW_TO_TRAIN = "train one with `python -m ars.distill teacher=<scored run> labelled=0.2 out=<dir>`"


def model_folder(model: str | Path) -> Path:
    """The saved model a ``model=`` names: the folder itself, or a distillation run's ``out`` (its
    ``model/``). Raises ``NotAProgressModel`` when neither holds a progress model."""
    from ars.distill.modeling_progress import check_saved_model

    folder = Path(model).expanduser()
    if (folder / "model" / "config.json").is_file() and not (folder / "config.json").is_file():
        folder = folder / "model"
    from ars.distill.errors import NotAProgressModel

    try:
        check_saved_model(folder.resolve())  # a local path, never read as a Hub id
    except NotAProgressModel as e:
        raise NotAProgressModel(f"curation.scorer.params.model: {e}; {HOW_TO_TRAIN}") from None
    return folder


class DistilledScorer:
    """Per-frame progress and uncertainty from a progress model trained by ``python -m ars.distill``."""

    name = "distilled"
    version = VERSION

    def __init__(self, model: str | None = None, threads: int | None = None) -> None:
        if not model:
            raise ValueError(
                f"model is not set: give curation.scorer.params.model=<saved model folder> ({HOW_TO_TRAIN}) "
                "or set dataset.progress_model"
            )
        if threads is not None and int(threads) < 1:
            raise ValueError(f"threads must be >= 1 or null (torch's default), got {threads}")
        self.folder = model_folder(model)
        self.config: dict[str, Any] = json.loads((self.folder / "config.json").read_text())
        self.threads = threads
        self._model: Any = None
        self._lock = threading.Lock()
        digest = hashlib.sha256()
        for name in ("config.json", "model.safetensors"):
            digest.update((self.folder / name).read_bytes())
        self._digest = digest.hexdigest()[:16]

    @property
    def tasks(self) -> list[str]:
        return list(self.config.get("tasks") or [])

    @property
    def cameras(self) -> list[str]:
        return list(self.config.get("camera_keys") or [])

    def provenance(self) -> dict[str, Any]:
        return {
            "scorer": self.name,
            "version": self.version,
            "model_sha256": self._digest,  # the weights and config, wherever the folder is
        }

    def check_episodes(self, trajectories: list[Trajectory]) -> None:
        """Before anything is scored: the run's camera is the one the model reads, and every episode's task
        is made of words it was trained on. Raises a named error naming what is missing."""
        from ars.distill.configuration_progress import task_words, vocabulary
        from ars.distill.errors import MissingCamera, UnseenTask

        known = set(vocabulary(self.tasks))
        for t in trajectories:
            if self.cameras != [t.camera]:
                raise MissingCamera(
                    f"the progress model {self.folder} reads camera(s) {', '.join(self.cameras)}, but a "
                    f"scorer sees one camera, dataset.camera={t.camera}: set dataset.camera={self.cameras[0]}"
                    + ("" if len(self.cameras) == 1 else " and use a model trained on that camera alone")
                )
            words = task_words(t.instruction)
            unseen = [w for w in words if w not in known]
            if unseen or not words:
                raise UnseenTask(
                    f"{t.key}: task {t.instruction!r} is not one the progress model {self.folder} can read: "
                    f"the word(s) {', '.join(map(repr, unseen)) or '(none)'} never appeared in the "
                    f"{len(self.tasks)} task string(s) it was trained on. Train a model on episodes of this "
                    f"task ({HOW_TO_TRAIN}), or score them with another scorer"
                )

    def _loaded(self) -> Any:
        with self._lock:
            if self._model is None:
                import torch

                from ars.distill.modeling_progress import ProgressRewardModel

                if self.threads is not None:
                    torch.set_num_threads(int(self.threads))
                self._model = ProgressRewardModel.from_pretrained(self.folder).eval()
            return self._model

    def score(self, trajectory: Trajectory) -> EpisodeScore:
        """Progress (T+1,) in [0, 1] at frames 0..T; ``extra["uncertainty"]`` (T+1,) >= 0 and its mean."""
        from ars.distill.episodes import resize_frames

        model = self._loaded()
        self.check_episodes([trajectory])
        cfg = model.config
        frames = resize_frames(trajectory.frames(), cfg.image_size)
        state = np.asarray(trajectory.feature(cfg.state_key), dtype=np.float32)
        progress, spread = model.progress_and_uncertainty(
            {cfg.camera_keys[0]: frames}, state, trajectory.instruction
        )
        u = spread.numpy().astype(np.float64)
        return EpisodeScore.dense(
            trajectory.key.index,
            progress.numpy(),
            self.provenance(),
            extra={"uncertainty": [round(float(x), 6) for x in u], "uncertainty_mean": float(u.mean())},
        )
