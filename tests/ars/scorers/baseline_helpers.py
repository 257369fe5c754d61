"""Helpers for the baseline-scorer tests: an in-memory trajectory whose frames say their own index, the
loopback vlm config, and reading back which frames a request showed. The loopback server they talk to is
a scripted TEST DOUBLE, not a model."""

from __future__ import annotations

import base64
import io

import numpy as np

from ars.data.trajectory import Trajectory

INSTRUCTION = "put the red cube on the plate"


def vlm(base_url: str, **settings) -> dict:
    """A vlm config for the loopback server (fast backoff, no retries unless set)."""
    return {
        "name": "loopback",
        "base_url": base_url,
        "model": "test-model",
        "backoff_s": 0.01,
        "max_retries": 0,
        **settings,
    }


def trajectory(n: int = 12, index: int = 0, instruction: str = INSTRUCTION) -> Trajectory:
    """n frames of 8x8 pixels; every pixel of frame i has value 20 * i (PNG keeps it exactly)."""
    frames = np.stack([np.full((8, 8, 3), 20 * i, np.uint8) for i in range(n)])
    return Trajectory.from_frames(frames, instruction, index=index)


def frames_shown(body: dict) -> list[int]:
    """Original frame indices of the images in a request (decoded from the pixels), in prompt order."""
    from PIL import Image

    out = []
    for msg in body.get("messages", []):
        content = msg.get("content")
        for part in content if isinstance(content, list) else []:
            if part.get("type") == "image_url":
                data = base64.b64decode(part["image_url"]["url"].split(",", 1)[1])
                out.append(int(np.asarray(Image.open(io.BytesIO(data)))[0, 0, 0]) // 20)
    return out
