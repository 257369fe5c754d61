"""Context media retention: the newest K media items stay as images, older ones become a text stub.

The stub keeps the evidence id, the sampled frame indices and the agent's note, so the agent can cite
or re-inspect the item. Pinned items (reference examples) always stay. Pure: returns a new message list
for the request and leaves the history untouched.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass


@dataclass(frozen=True)
class MediaSlot:
    message_index: int
    evidence_id: str | None  # None for reference media
    frames: tuple[int, ...] = ()
    note: str = ""
    pinned: bool = False


def _stub(slot: MediaSlot) -> dict:
    what = f"media {slot.evidence_id}" if slot.evidence_id else "media"
    text = f"[{what} (frames {list(slot.frames)}) dropped from the context to save tokens"
    text += f"; your note: {slot.note}" if slot.note else ""
    return {"type": "text", "text": text + "; cite it by id or inspect again to see it]"}


def retain(messages: list[dict], slots: list[MediaSlot], keep: int) -> list[dict]:
    """``messages`` with the images of all but the newest ``keep`` unpinned slots replaced by stubs."""
    unpinned = [s for s in slots if not s.pinned]
    drop = unpinned[: max(0, len(unpinned) - keep)]
    if not drop:
        return messages
    out = list(messages)
    for slot in drop:
        msg = copy.copy(out[slot.message_index])
        content = msg.get("content")
        if isinstance(content, list):
            kept = [p for p in content if p.get("type") not in ("image_url", "video_url")]
            msg["content"] = [*kept, _stub(slot)]
        out[slot.message_index] = msg
    return out
