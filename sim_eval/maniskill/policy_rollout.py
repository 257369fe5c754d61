"""Roll out a LeRobot policy checkpoint in the ArsPickPlace scene and record success.

Observations follow the demo datasets' features (``observation.state``, and the configured
``env_state_keys`` composed into ``observation.environment_state`` by ``policy.env_state``), read from
the simulator the same way the recorder does, so a policy trained on the embedded data runs unchanged.
Initial states come from evaluation seeds disjoint from the data-generation seeds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim_eval.maniskill.recording import read_frame_values, render_main

_EVAL_CODE = 3  # data generation uses 1 (demo) and 2 (rollout)


def eval_seed(seed: int, index: int) -> int:
    """Reset seed of evaluation episode ``index`` (pure in (seed, index))."""
    state = np.random.SeedSequence([int(seed), _EVAL_CODE, int(index)]).generate_state(1)
    return int(state[0] & 0x7FFFFFFF)


@dataclass
class EpisodeResult:
    index: int
    seed: int
    success: bool
    steps: int
    instruction: str
    video: str | None = None


def load_policy(pretrained: Path) -> tuple[Any, Any, Any]:
    """(policy, preprocessor, postprocessor) from a LeRobot ``pretrained_model`` folder."""
    import json

    from lerobot.policies.factory import get_policy_class, make_pre_post_processors

    import policy.mlp_chunk  # noqa: F401 - registers the project's own LeRobot policy type

    kind = json.loads((Path(pretrained) / "config.json").read_text())["type"]
    policy = get_policy_class(kind).from_pretrained(pretrained)
    policy.eval()
    pre, post = make_pre_post_processors(policy.config, pretrained_path=str(pretrained))
    return policy, pre, post


def write_video(frames: list[np.ndarray], path: Path, fps: int) -> Path:
    """An H.264 mp4 of ``frames`` (each H x W x 3 uint8) at ``fps``, written atomically; libx264's
    per-video report (about 20 lines) is silenced."""
    import av
    import av.logging

    from ars.common import atomic

    av.logging.set_level(av.logging.ERROR)

    def write(tmp: Path) -> None:
        with av.open(str(tmp), "w", format="mp4") as c:
            s = c.add_stream("libx264", rate=fps)
            s.height, s.width = frames[0].shape[:2]
            s.pix_fmt = "yuv420p"
            for f in frames:
                for p in s.encode(av.VideoFrame.from_ndarray(np.ascontiguousarray(f), format="rgb24")):
                    c.mux(p)
            for p in s.encode():
                c.mux(p)

    return atomic.write_bytes_with(path, write)


def run_episode(
    env: Any,
    policy: Any,
    pre: Any,
    post: Any,
    seed: int,
    state_key: str,
    env_state_keys: list[str],
    max_steps: int,
    video: Path | None = None,
    fps: int = 10,
) -> tuple[bool, int]:
    """One episode: (success, control steps taken). Stops at the first successful step."""
    import torch

    _, info = env.reset(seed=seed, options={"reconfigure": True})
    policy.reset()
    from policy import env_state

    terms = env_state.parse(env_state_keys)
    cameras = list(getattr(policy.config, "image_features", {}) or {})  # image policies (pi05) see `main`
    instruction = env.unwrapped.episode_config.instruction
    # A policy that says when it reads its input (the MLP chunk policy between two chunks does not) gets
    # no observation built for the steps it only pops a queued action: the same actions, less work.
    needs = getattr(policy, "needs_observation", None)
    frames = []
    success, steps = False, 0
    for steps in range(1, max_steps + 1):  # noqa: B007 - steps is the count after the loop
        image = render_main(env) if (video is not None or cameras) else None
        if video is not None:
            frames.append(image)
        if needs is not None and not cameras and not needs():
            with torch.no_grad():
                action = post(policy.select_action({}))
        else:
            # ``info`` is evaluate() of this state, computed by the reset or the last step: evaluating
            # once per step, not three times (it is deterministic in the state)
            v = read_frame_values(env, info)
            batch = {"observation.state": torch.as_tensor(v[state_key])[None], "task": [instruction]}
            if terms:
                batch["observation.environment_state"] = torch.as_tensor(env_state.compose(v, terms))[None]
            for cam in cameras:
                batch[cam] = torch.as_tensor(image).permute(2, 0, 1)[None].float() / 255.0
            with torch.no_grad():
                action = post(policy.select_action(pre(batch)))
        info = env.step(np.asarray(action.reshape(-1).cpu().numpy(), dtype=np.float32))[4]
        if bool(info["success"][0]):
            success = True
            break
    if video is not None:
        frames.append(render_main(env))
        write_video(frames, video, fps)
    return success, steps
