"""Configuration of the causal progress model (registered with LeRobot's reward models as ``ars_progress``).

LeRobot's plugin lookup (``lerobot.rewards.factory._get_reward_model_cls_from_name``) strips ``Config`` from
the config class's ``__name__``, appends ``RewardModel`` and imports that name from this module's path with
``configuration_`` replaced by ``modeling_``. So the class is named ``ProgressConfig`` (its model is
``ProgressRewardModel`` in ``ars.distill.modeling_progress``); ``ProgressModelConfig`` is the same class
under the name the issue uses.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from lerobot.configs import FeatureType, PolicyFeature
from lerobot.configs.rewards import RewardModelConfig

from ars.distill.errors import PrivilegedInput, ProgressConfigError

TYPE_NAME = "ars_progress"
_WORD = re.compile(r"[a-z0-9]+")


def task_words(task: str) -> list[str]:
    """The words of a task string, lower-cased, punctuation dropped: "Pick up the RED cube." ->
    ["pick", "up", "the", "red", "cube"]."""
    return _WORD.findall(str(task).lower())


def vocabulary(tasks: list[str]) -> list[str]:
    """Every word of ``tasks``, sorted: the rows of the task embedding."""
    return sorted({w for t in tasks for w in task_words(t)})


PRIVILEGED_PREFIX = "privileged."


@RewardModelConfig.register_subclass(TYPE_NAME)
@dataclass
class ProgressConfig(RewardModelConfig):
    """A per-frame CNN (shared across cameras) + state MLP + task embedding over a causal frame stack,
    feeding an ensemble of heads.

    Args:
        camera_keys: the image features read (one or more, e.g. ``observation.images.main``); every camera
            goes through the same CNN and their features are concatenated in this order.
        state_key: the proprioception feature (``observation.state``).
        state_dim: its width D.
        image_size: frames are resized to ``image_size`` x ``image_size`` pixels before the CNN.
        tasks: the task strings of the training episodes (the dataset's ``meta/tasks``). A task is
            embedded as the mean of its words' embeddings (:func:`task_words`; the vocabulary is every word
            of ``tasks``), so an instruction never seen whole but made of known words ("the green cube"
            after "the green sphere" and "the red cube") is understood; a word never seen is an error.
        frame_stack: k, the prediction at frame t reads frames t-k+1..t (frame 0 repeated before the start).
        ensemble: number of heads; progress is their mean, uncertainty their spread (population std).
        conv_channels: output channels of the stride-2 convolutions of the per-frame CNN.
        frame_dim: width of one camera frame's feature.
        state_hidden: width of the state MLP's output.
        task_dim: width of the task embedding.
        head_hidden: hidden widths of each head's MLP.
        task_key: batch key of the task string(s) (LeRobot's ``task``).
        target_key: batch key of the target progress (B,) in [0, 1] that ``forward`` regresses on.
        head_mask_key: optional batch key of per-head bootstrap weights (B, ensemble) in ``forward``.
    """

    camera_keys: list[str] = field(default_factory=lambda: ["observation.images.main"])
    state_key: str = "observation.state"
    state_dim: int = 8
    image_size: int = 64
    tasks: list[str] = field(default_factory=list)
    frame_stack: int = 4
    ensemble: int = 5
    conv_channels: tuple[int, ...] = (16, 32, 32)
    frame_dim: int = 64
    state_hidden: int = 64
    task_dim: int = 16
    head_hidden: tuple[int, ...] = (128, 128)
    task_key: str = "task"
    target_key: str = "progress"
    head_mask_key: str = "progress_head_mask"
    # Small enough for CPU control loops; ``device=cuda`` moves it.
    device: str | None = "cpu"

    def __post_init__(self) -> None:
        super().__post_init__()
        self.camera_keys = [str(k) for k in self.camera_keys]
        self.tasks = [str(t) for t in self.tasks]
        self.conv_channels = tuple(int(c) for c in self.conv_channels)
        self.head_hidden = tuple(int(h) for h in self.head_hidden)
        self._check_inputs()
        self._check_sizes()
        for key in self.camera_keys:
            self.input_features.setdefault(
                key, PolicyFeature(type=FeatureType.VISUAL, shape=(3, self.image_size, self.image_size))
            )
        self.input_features.setdefault(
            self.state_key, PolicyFeature(type=FeatureType.STATE, shape=(self.state_dim,))
        )
        self.output_features.setdefault("reward", PolicyFeature(type=FeatureType.REWARD, shape=(1,)))

    def _check_inputs(self) -> None:
        if not self.camera_keys:
            raise ProgressConfigError("camera_keys is empty: name at least one image feature to read")
        if len(set(self.camera_keys)) != len(self.camera_keys):
            raise ProgressConfigError(f"camera_keys repeats a key: {self.camera_keys}")
        asked = [*self.camera_keys, self.state_key, *self.input_features]
        privileged = sorted({k for k in asked if k.startswith(PRIVILEGED_PREFIX)})
        if privileged:
            raise PrivilegedInput(
                f"the progress model may read only what a real robot records (cameras and "
                f"observation.state); {', '.join(privileged)} are simulator-only '{PRIVILEGED_PREFIX}*' "
                f"features: drop them from camera_keys / state_key / input_features"
            )

    def _check_sizes(self) -> None:
        sizes = {
            "state_dim": self.state_dim,
            "image_size": self.image_size,
            "frame_stack": self.frame_stack,
            "ensemble": self.ensemble,
            "frame_dim": self.frame_dim,
            "state_hidden": self.state_hidden,
            "task_dim": self.task_dim,
        }
        sizes |= {f"conv_channels[{i}]": c for i, c in enumerate(self.conv_channels)}
        sizes |= {f"head_hidden[{i}]": h for i, h in enumerate(self.head_hidden)}
        bad = {name: v for name, v in sizes.items() if int(v) < 1}
        if bad:
            raise ProgressConfigError(f"sizes must be >= 1, got {bad}")
        if not self.conv_channels or not self.head_hidden:
            raise ProgressConfigError("conv_channels and head_hidden need at least one layer each")
        if not self.tasks:
            raise ProgressConfigError(
                "tasks is empty: give the task strings of the training episodes (the dataset's meta/tasks); "
                "their words are the task embedding's vocabulary"
            )
        wordless = [t for t in self.tasks if not task_words(t)]
        if wordless:
            raise ProgressConfigError(f"tasks {wordless} have no words (letters or digits) to embed")
        repeated = sorted({t for t in self.tasks if self.tasks.count(t) > 1})
        if repeated:
            raise ProgressConfigError(f"tasks repeats {repeated}: each task string must appear once")

    @property
    def observation_delta_indices(self) -> list[int]:
        """Frames t-k+1..t, so LeRobot's dataset delivers the causal stack (clamped to the episode)."""
        return list(range(1 - self.frame_stack, 1))

    def validate_features(self) -> None:
        for key in self.camera_keys:
            feature = self.input_features.get(key)
            if feature is None or feature.type is not FeatureType.VISUAL:
                raise ProgressConfigError(f"camera key {key!r} must be a VISUAL input feature, got {feature}")


# The name for the config; ``__name__`` stays ``ProgressConfig`` for LeRobot's lookup.
ProgressModelConfig = ProgressConfig
