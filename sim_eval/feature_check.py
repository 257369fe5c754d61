"""The features a run will read, checked against what its datasets have, before the data step.

:func:`available` reads each configured dataset's features from its metadata (``meta/info.json``) or, for
data the data step will build, from the features its generator declares (with the camera when the data
step renders it for a visual scorer). :func:`required` lists what the scorer and the policy will read,
each with who reads it. :func:`check` raises ConfigError naming the missing or mismatched key, who needs
it, and what the dataset has; nothing has been built or decoded yet when it runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ars.common.config import ConfigError
from ars.data.dataset_info import info_features
from policy.image_chunks import resolve_cameras, video_keys

Features = dict[str, dict]  # feature name -> {"dtype": ..., "shape": [...]}
BOOKKEEPING = ("timestamp", "frame_index", "episode_index", "index", "task_index")  # LeRobot's own columns


def _generated(cfg: Any, entry: Any) -> Features | None:
    """What the project's generator will write for ``entry``, or None for the user's own data."""
    b = cfg.dataset.build
    if b.kind == "none":
        return None
    from sim_eval.maniskill.features import IMAGE_KEY, lerobot_features

    feats = {k: dict(v) for k, v in lerobot_features(b.image_size).items()}
    if b.kind == "maniskill_benchmark":
        from ars.scoring.run_config import frames_needed

        will_render = frames_needed(cfg) and (entry.source == "rollout" or cfg.curation.score_demos)
        if not will_render and not _rendered(Path(entry.root)):
            del feats[IMAGE_KEY]
    return feats


def _rendered(root: Path) -> bool:
    feats = info_features(root)
    return feats is not None and any(v.get("dtype") == "video" for v in feats.values())


def dataset_features(root: Path) -> Features | None:
    """The features of the LeRobot dataset at ``root`` from its ``meta/info.json`` (None: not there)."""
    return info_features(root)


def available(cfg: Any) -> dict[str, Features]:
    """dataset name -> its features (metadata, or the generator's declaration for data it will build)."""
    out: dict[str, Features] = {}
    for i, e in enumerate(cfg.dataset.datasets):
        generated = _generated(cfg, e)
        feats = generated if generated is not None else dataset_features(Path(e.root))
        if feats is None:
            raise ConfigError(
                f"dataset {e.name}: no LeRobot dataset at {e.root} (no meta/info.json); point "
                f"dataset.datasets[{i}].root (or dataset.demos / dataset.rollouts) at a LeRobot v3 folder"
            )
        out[e.name] = feats
    return out


def required(cfg: Any, feats: dict[str, Features]) -> list[tuple[str, str, str]]:
    """(dataset name, feature, who reads it) for every feature the run will read."""
    from ars.scoring.run_config import frames_needed

    need: list[tuple[str, str, str]] = []
    c, d = cfg.curation, cfg.dataset
    scorer = c.scorer.name
    for e in d.datasets:
        scored = e.source != "demo" or c.score_demos
        if scorer != "none" and scored and frames_needed(cfg):
            need.append((e.name, d.camera, f"curation.scorer={scorer} (dataset.camera)"))
        if scored and (scorer == "privileged" or _oracle(cfg)):
            who = "curation.scorer=privileged" if scorer == "privileged" else "vlm=sim_oracle (a test double)"
            if "privileged.goals" not in feats[e.name]:
                from ars.scorers.privileged import FEATURES

                need += [(e.name, f, f"{who}: simulator state") for f in FEATURES]
            success = (c.scorer.params or {}).get("success_feature", "next.success")
            need.append((e.name, success, f"{who}: per-frame success"))
        if "train" in cfg.stages:
            need += [(e.name, k, who) for k, who in _policy_reads(cfg, e.name, feats[e.name])]
    return need


def _oracle(cfg: Any) -> bool:
    from ars.scorers.ars import ORACLE

    return cfg.curation.scorer.name == "ars" and bool(cfg.get("vlm")) and cfg.vlm.get("name") == ORACLE


def _policy_reads(cfg: Any, name: str, feats: Features) -> list[tuple[str, str]]:
    from policy.env_state import parse, source_keys

    p = cfg.policy
    reads = [(p.state_key, f"policy.state_key ({p.name})"), ("action", f"policy={p.name}: the actions")]
    reads += [(k, f"policy.env_state_keys ({p.name})") for k in source_keys(parse(list(p.env_state_keys)))]
    if p.inputs == "image":
        if p.get("cameras") == "all" and not video_keys(feats):
            raise ConfigError(
                f"policy={p.name} reads camera images (policy.cameras={p.get('cameras')}), but dataset "
                f"{name} has no camera (video feature); on the embedded data use a state policy (mlp_chunk)"
            )
        cams = resolve_cameras(p.get("cameras"), cfg.dataset.camera, feats)
        reads += [(cam, f"policy={p.name}: camera input") for cam in cams]
    return reads


def check(cfg: Any) -> dict[str, Features]:
    """Raise ConfigError for the first dataset that lacks a feature the run reads (or has it as a
    non-video feature where a camera is read, or with another width than the other datasets); returns
    the features of every dataset."""
    feats = available(cfg)
    for name, key, who in required(cfg, feats):
        have = feats[name]
        if key not in have:
            hint = ""
            if key.startswith("privileged."):
                hint = (
                    "; data recorded on a robot has no simulator state: choose a scorer that reads the video "
                    "(curation=ars_ref, ars, gvl, topreward), curves from a file (curation=external) or none "
                    "(curation=vanilla); and a policy that reads only robot data (policy=act, policy=pi05)"
                )
            listed = sorted(k for k in have if k not in BOOKKEEPING)
            raise ConfigError(
                f"dataset {name} has no feature {key!r}, which {who} reads; it has: {', '.join(listed)}{hint}"
            )
        if "camera" in who or "dataset.camera" in who:
            if have[key].get("dtype") not in ("video", "image"):
                raise ConfigError(
                    f"dataset {name}: {key!r} ({who}) is not a camera (dtype {have[key].get('dtype')}); "
                    f"its cameras: {video_keys(have) or 'none'}"
                )
    _same_widths(cfg, feats)
    return feats


def _same_widths(cfg: Any, feats: dict[str, Features]) -> None:
    """State and action must have one width across the datasets the policy trains on together."""
    if "train" not in cfg.stages or len(feats) < 2:
        return
    for key in (cfg.policy.state_key, "action"):
        shapes = {n: tuple(f[key]["shape"]) for n, f in feats.items() if key in f}
        if len(set(shapes.values())) > 1:
            raise ConfigError(
                f"{key} differs in shape between the datasets: {shapes}; train on matching data"
            )
