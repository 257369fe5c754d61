"""The causal progress model as a LeRobot reward model (type ``ars_progress``).

Per frame t: each camera frame goes through one shared CNN, the (normalised) state through an MLP; their
concatenation is the frame's feature. The features of frames t-k+1..t (frame 0 repeated before the start)
and the task's embedding feed ``ensemble`` independent head MLPs; each head's sigmoid is a progress guess
in [0, 1]. Progress = the heads' mean, uncertainty = their population std. Nothing reads a frame after t.

State normalisation (dataset mean/std) lives in buffers of the model, so the saved folder alone scores an
episode or runs online, with or without LeRobot's processor pipeline.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from huggingface_hub.constants import CONFIG_NAME, SAFETENSORS_SINGLE_FILE
from lerobot.rewards.pretrained import PreTrainedRewardModel
from torch import Tensor, nn

import ars.distill.inputs as inputs
from ars.distill.configuration_progress import TYPE_NAME, ProgressConfig, task_words, vocabulary
from ars.distill.errors import NotAProgressModel, ProgressInputError, UnseenTask
from ars.distill.network import EnsembleHeads, FrameEncoder, mean_and_spread

EPISODE_CHUNK = 512  # frames encoded per CNN call when scoring a whole episode (bounds memory)


class ProgressRewardModel(PreTrainedRewardModel):
    """Progress in [0, 1] and its uncertainty per frame, from cameras + state + task, causally."""

    config_class = ProgressConfig
    name = TYPE_NAME

    def __init__(
        self,
        config: ProgressConfig,
        dataset_stats: Mapping[str, Mapping[str, Any]] | None = None,
        **kwargs: Any,  # LeRobot's factory also passes dataset_meta; the config already names the features
    ) -> None:
        super().__init__(config)
        self.config: ProgressConfig = config
        self.encoder = FrameEncoder(config.image_size, config.conv_channels, config.frame_dim)
        self.state_mlp = nn.Sequential(
            nn.Linear(config.state_dim, config.state_hidden),
            nn.ReLU(),
            nn.Linear(config.state_hidden, config.state_hidden),
            nn.ReLU(),
        )
        self.vocabulary = vocabulary(config.tasks)
        pad = len(self.vocabulary)  # the padding row: left out of the mean, never trained
        self.task_embedding = nn.EmbeddingBag(pad + 1, config.task_dim, mode="mean", padding_idx=pad)
        self.feature_dim = len(config.camera_keys) * config.frame_dim + config.state_hidden
        stack_dim = config.frame_stack * self.feature_dim + config.task_dim
        self.heads = EnsembleHeads(stack_dim, config.head_hidden, config.ensemble)
        self.register_buffer("state_mean", torch.zeros(config.state_dim))
        self.register_buffer("state_std", torch.ones(config.state_dim))
        # the uncertainty is the heads' spread times this factor, fitted on held-out episodes so that the
        # teacher lies inside mean +- 1.28 x uncertainty at 80 % of their frames (set_uncertainty_scale)
        self.register_buffer("uncertainty_scale", torch.ones(()))
        self._word_rows = {word: i for i, word in enumerate(self.vocabulary)}
        stats = (dataset_stats or {}).get(config.state_key)
        if stats is not None:
            self.set_state_stats(stats["mean"], stats["std"])

    # -- inputs ---------------------------------------------------------------------------------------

    def set_state_stats(self, mean: Tensor | np.ndarray, std: Tensor | np.ndarray) -> None:
        """Normalise the state with the dataset's per-dimension mean and std, each (D,)."""
        mean = torch.as_tensor(np.asarray(mean), dtype=torch.float32).reshape(-1)
        std = torch.as_tensor(np.asarray(std), dtype=torch.float32).reshape(-1)
        if mean.numel() != self.config.state_dim or std.numel() != self.config.state_dim:
            raise ProgressInputError(
                f"state stats of width {mean.numel()}/{std.numel()} for a state of width "
                f"{self.config.state_dim}"
            )
        self.state_mean.copy_(mean)
        self.state_std.copy_(std.clamp_min(1e-6))

    def set_uncertainty_scale(self, scale: float) -> None:
        """Multiply the heads' spread by ``scale`` (> 0) from now on (a calibration on held-out data)."""
        if not scale > 0:
            raise ProgressInputError(f"uncertainty scale must be > 0, got {scale}")
        self.uncertainty_scale.fill_(float(scale))

    def progress_uncertainty(self, probs: Tensor) -> tuple[Tensor, Tensor]:
        """(N, ensemble) head probabilities -> progress (N,), the heads' mean, and uncertainty (N,), their
        spread times ``uncertainty_scale``."""
        progress, spread = mean_and_spread(probs)
        return progress, spread * self.uncertainty_scale

    def task_index(self, tasks: Sequence[str]) -> Tensor:
        """Task strings -> (B, L) int64 word rows of the task embedding, padded; a task with a word the
        model never saw in training is :class:`UnseenTask`."""
        words = [task_words(t) for t in tasks]
        for task, ws in zip(tasks, words, strict=True):
            unseen = [w for w in ws if w not in self._word_rows]
            if unseen or not ws:
                raise UnseenTask(
                    f"task {task!r} is not one the model can read: "
                    + (f"the word(s) {', '.join(map(repr, unseen))} never" if ws else "it has no words that")
                    + f" appeared in the {len(self.config.tasks)} task string(s) of its training episodes "
                    f"(config.tasks, saved in the model's config.json; {len(self._word_rows)} words known). "
                    "Score this task's episodes with a model trained on them, or another scorer."
                )
        pad = len(self.vocabulary)
        width = max(len(ws) for ws in words) if words else 1
        rows = [[self._word_rows[w] for w in ws] + [pad] * (width - len(ws)) for ws in words]
        return torch.tensor(rows, dtype=torch.long, device=self.state_mean.device).reshape(len(words), width)

    # -- the network ----------------------------------------------------------------------------------

    def frame_features(self, images: Mapping[str, Tensor], state: Tensor) -> Tensor:
        """Per-frame features: images key -> (N, 3, H, W) in [0, 1], state (N, D) raw -> (N, feature_dim)."""
        device = self.state_mean.device
        parts = [self.encoder(images[key].to(device)) for key in self.config.camera_keys]
        parts.append(self.state_mlp((state.to(device) - self.state_mean) / self.state_std))
        return torch.cat(parts, dim=1)

    def head_probabilities(self, stacks: Tensor, task_rows: Tensor) -> Tensor:
        """Stacked features (N, k, feature_dim), oldest first, task word rows (N, L) -> (N, ensemble) in
        [0, 1]."""
        x = torch.cat([stacks.flatten(1), self.task_embedding(task_rows)], dim=1)
        return torch.sigmoid(self.heads(x))

    # -- a whole episode ------------------------------------------------------------------------------

    def episode_head_probabilities(
        self, frames: inputs.FrameInput, state: Tensor | np.ndarray, task: str
    ) -> Tensor:
        """Every head's progress at every frame of one episode: (T, ensemble) in [0, 1].

        ``frames``: (T, 3, H, W) uint8 or float per camera (a mapping camera key -> frames, or one array
        for a one-camera model); ``state``: (T, D). Row t uses frames and states 0..t only.
        """
        cams = inputs.camera_frames(frames, self.config.camera_keys)
        state = inputs.as_state(state, self.config.state_dim, self.config.state_key)
        lengths = {key: int(v.shape[0]) for key, v in cams.items()} | {self.config.state_key: len(state)}
        if len(set(lengths.values())) != 1 or state.ndim != 2:
            raise ProgressInputError(
                f"frames and state must share one time axis (T, ...), got lengths {lengths}"
            )
        n = len(state)
        feats = []
        for start in range(0, n, EPISODE_CHUNK):
            chunk = slice(start, start + EPISODE_CHUNK)
            images = {key: inputs.as_unit_frames(v[chunk], key) for key, v in cams.items()}
            feats.append(self.frame_features(images, state[chunk]))
        features = (
            torch.cat(feats) if feats else torch.zeros(0, self.feature_dim, device=self.state_mean.device)
        )
        stacks = features[inputs.causal_index(n, self.config.frame_stack).to(features.device)]
        return self.head_probabilities(stacks, self.task_index([task] * n))

    @torch.no_grad()
    def progress_and_uncertainty(
        self, frames: inputs.FrameInput, state: Tensor | np.ndarray, task: str
    ) -> tuple[Tensor, Tensor]:
        """Score one episode: progress (T,) in [0, 1] and uncertainty (T,) >= 0, at original frame indices."""
        return self.progress_uncertainty(self.episode_head_probabilities(frames, state, task))

    # -- LeRobot batches ------------------------------------------------------------------------------

    def batch_head_probabilities(self, batch: Mapping[str, Any]) -> Tensor:
        """(B, ensemble) head progress at the last frame of each item.

        ``batch[camera]``: (B, 3, H, W) or a stack (B, n, 3, H, W) ending at the frame scored, as LeRobot's
        dataset delivers it with ``observation_delta_indices``; ``batch[state_key]``: (B, D) or (B, n, D);
        ``batch[task_key]``: a task string or B of them.
        """
        k = self.config.frame_stack
        stacks = {
            key: inputs.last_k(
                inputs.as_unit_frames(torch.as_tensor(inputs.required(batch, key, "batch")), key), k, 3
            )
            for key in self.config.camera_keys
        }
        state = inputs.as_state(
            inputs.required(batch, self.config.state_key, "batch"),
            self.config.state_dim,
            self.config.state_key,
        )
        state = inputs.last_k(state, k, 1)
        b = len(state)
        if any(len(v) != b for v in stacks.values()):
            raise ProgressInputError(
                f"batch sizes differ: state {b}, cameras {[len(v) for v in stacks.values()]}"
            )
        images = {key: v.flatten(0, 1) for key, v in stacks.items()}  # (B*k, 3, H, W)
        features = self.frame_features(images, state.flatten(0, 1)).view(b, k, self.feature_dim)
        tasks = inputs.task_list(inputs.required(batch, self.config.task_key, "batch"), b)
        return self.head_probabilities(features, self.task_index(tasks))

    @torch.no_grad()
    def compute_reward(self, batch: dict[str, Any]) -> Tensor:
        """Progress (B,) in [0, 1] at the last frame of each item (see also :meth:`compute_uncertainty`)."""
        return self.progress_uncertainty(self.batch_head_probabilities(batch))[0]

    @torch.no_grad()
    def compute_uncertainty(self, batch: dict[str, Any]) -> Tensor:
        """Uncertainty (B,) >= 0, the heads' spread at the last frame of each item (0 when they agree)."""
        return self.progress_uncertainty(self.batch_head_probabilities(batch))[1]

    def forward(self, batch: dict[str, Any]) -> tuple[Tensor, dict[str, float]]:
        """Training loss: the mean over heads of each head's MSE to ``batch[target_key]`` (B,) in [0, 1].

        ``batch[head_mask_key]`` (B, ensemble), optional: per-head bootstrap weights (0 leaves an item out
        of a head's loss), so the heads see different resamples of the data and disagree off it.
        """
        probs = self.batch_head_probabilities(batch)
        target = torch.as_tensor(inputs.required(batch, self.config.target_key, "batch"), dtype=probs.dtype)
        target = target.to(probs.device).reshape(-1, 1)
        if len(target) != len(probs):
            raise ProgressInputError(
                f"{self.config.target_key}: {len(target)} targets for {len(probs)} items"
            )
        weights = batch.get(self.config.head_mask_key)
        weights = torch.ones_like(probs) if weights is None else torch.as_tensor(weights).to(probs)
        if weights.shape != probs.shape:
            raise ProgressInputError(
                f"{self.config.head_mask_key}: expected shape {tuple(probs.shape)}, "
                f"got {tuple(weights.shape)}"
            )
        per_head = ((probs - target).square() * weights).sum(0) / weights.sum(0).clamp_min(1e-8)
        loss = per_head.mean()
        info = {"loss": float(loss.detach()), "spread": float(mean_and_spread(probs.detach())[1].mean())}
        info |= {f"mse_head{i}": float(v) for i, v in enumerate(per_head.detach())}
        return loss, info

    # -- saved folders --------------------------------------------------------------------------------

    @classmethod
    def from_pretrained(
        cls, pretrained_name_or_path: str | Path, *, strict: bool = True, **kwargs: Any
    ) -> ProgressRewardModel:
        """Load a folder written by ``save_pretrained`` (or a Hub repo id); a folder that holds no progress
        model is :class:`NotAProgressModel`. Loading is strict: every weight must be there."""
        check_saved_model(pretrained_name_or_path)
        return super().from_pretrained(pretrained_name_or_path, strict=strict, **kwargs)


def check_saved_model(path: str | Path) -> None:
    """Raise :class:`NotAProgressModel` unless ``path`` is a saved progress model folder or a Hub repo id."""
    text = str(path)
    folder = Path(text).expanduser()
    looks_local = folder.exists() or text.startswith(("/", ".", "~")) or text.count("/") != 1
    if not looks_local:
        return  # an ``owner/name`` Hub id: LeRobot downloads it
    expected = (
        f"a saved progress model folder holds {CONFIG_NAME} (type {TYPE_NAME!r}) and "
        f"{SAFETENSORS_SINGLE_FILE}, as ProgressRewardModel.save_pretrained(folder) writes them"
    )
    if not folder.is_dir():
        raise NotAProgressModel(f"{text} is not a folder; {expected}")
    missing = [name for name in (CONFIG_NAME, SAFETENSORS_SINGLE_FILE) if not (folder / name).is_file()]
    if missing:
        raise NotAProgressModel(
            f"{folder} is not a saved progress model: no {', '.join(missing)}; {expected}"
        )
    try:
        kind = json.loads((folder / CONFIG_NAME).read_text()).get("type")
    except (json.JSONDecodeError, AttributeError) as e:
        raise NotAProgressModel(f"{folder / CONFIG_NAME} is not a JSON config ({e}); {expected}") from e
    if kind != TYPE_NAME:
        raise NotAProgressModel(f"{folder} holds a {kind!r} model, not {TYPE_NAME!r}; {expected}")
