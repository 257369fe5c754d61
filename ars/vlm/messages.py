"""Builders for OpenAI-format chat messages: text and image parts, tool results, assistant turns.

Images are numpy ``uint8`` arrays of shape (H, W, 3), RGB, encoded with PIL as PNG (lossless) or JPEG
(smaller; ``quality`` 1..100) into base64 data URLs. Pure functions apart from the encoding.
"""

from __future__ import annotations

import base64
import io
import json
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ars.vlm.request_body import DataURL

if TYPE_CHECKING:
    from ars.vlm.reply import Reply

Image = np.ndarray | dict[str, Any]  # an RGB array, or an image part already built by image_part()


def encode_image(image: np.ndarray, fmt: str = "png", quality: int = 90) -> str:
    """``data:image/...;base64,...`` URL of an (H, W, 3) uint8 RGB array."""
    from PIL import Image as PILImage

    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        got = f"{type(image).__name__}" + (
            f" {image.dtype} {image.shape}" if isinstance(image, np.ndarray) else ""
        )
        raise ValueError(f"an image must be a uint8 numpy array of shape (H, W, 3), got {got}")
    if fmt not in ("png", "jpeg"):
        raise ValueError(f"image format {fmt!r} is unknown; use png or jpeg")
    buf = io.BytesIO()
    pil = PILImage.fromarray(np.ascontiguousarray(image))  # (H, W, 3) uint8 -> RGB
    if fmt == "png":
        pil.save(buf, format="PNG")
    else:
        pil.save(buf, format="JPEG", quality=int(quality))
    return DataURL(f"data:image/{fmt};base64,{base64.b64encode(buf.getvalue()).decode('ascii')}")


def image_part(image: Image, fmt: str = "png", quality: int = 90) -> dict[str, Any]:
    """An ``image_url`` content part; a part that is already built is returned unchanged."""
    if isinstance(image, dict):
        if image.get("type") != "image_url":
            raise ValueError(f"expected an image_url part, got a part of type {image.get('type')!r}")
        return image
    return {"type": "image_url", "image_url": {"url": encode_image(image, fmt, quality)}}


def text_part(text: str) -> dict[str, Any]:
    """A ``text`` content part."""
    return {"type": "text", "text": text}


def system_message(text: str) -> dict[str, Any]:
    return {"role": "system", "content": text}


def user_message(
    text: str, images: Sequence[Image] = (), fmt: str = "png", quality: int = 90
) -> dict[str, Any]:
    """A user turn: plain text, or text followed by images."""
    if not images:
        return {"role": "user", "content": text}
    return {"role": "user", "content": [text_part(text), *(image_part(i, fmt, quality) for i in images)]}


def tool_result_messages(
    call_id: str,
    text: str,
    images: Sequence[Image],
    media_in_tool: bool,
    fmt: str = "png",
    quality: int = 90,
) -> list[dict[str, Any]]:
    """The messages answering tool call ``call_id``: one, or two when media must leave the tool message.

    ``media_in_tool=True``: one tool message whose content is the text then the images.
    ``media_in_tool=False`` (servers that accept only text in tool messages): the tool message carries the
    text plus a note, and a user message right after it carries the images, labelled with the call id.
    """
    if not images:
        return [{"role": "tool", "tool_call_id": call_id, "content": text}]
    parts = [image_part(i, fmt, quality) for i in images]
    if media_in_tool:
        return [{"role": "tool", "tool_call_id": call_id, "content": [text_part(text), *parts]}]
    n = len(parts)
    note = f"\n[{n} image{'s' if n != 1 else ''} from this call follow in the next message]"
    return [
        {"role": "tool", "tool_call_id": call_id, "content": text + note},
        {"role": "user", "content": [text_part(f"Images returned by tool call {call_id}:"), *parts]},
    ]


def assistant_message(reply: Reply, include_reasoning: bool = False) -> dict[str, Any]:
    """The assistant turn to append to the history after ``reply`` (its text and tool calls).

    Tool calls keep the raw argument string the model wrote, so a malformed call is shown back verbatim
    next to the error the harness returns for it. ``include_reasoning`` adds ``reasoning_content`` for
    chat templates that can keep earlier reasoning (e.g. Qwen3.6's preserve_thinking); off by default
    because it grows every later prompt.
    """
    msg: dict[str, Any] = {"role": "assistant", "content": reply.text}
    if reply.tool_calls:
        msg["tool_calls"] = [
            {
                "id": c.id,
                "type": "function",
                "function": {"name": c.name, "arguments": c.raw_arguments},
            }
            for c in reply.tool_calls
        ]
    if include_reasoning and reply.reasoning:
        msg["reasoning_content"] = reply.reasoning
    return msg


def function_tool(name: str, description: str, parameters: dict[str, Any]) -> dict[str, Any]:
    """An OpenAI ``tools`` entry; ``parameters`` is a JSON schema of the arguments object."""
    json.dumps(parameters)  # fail here, not at send time, on a schema that is not JSON
    return {
        "type": "function",
        "function": {"name": name, "description": description, "parameters": parameters},
    }
