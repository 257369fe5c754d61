"""In-context references for ARS (``ars_ref``): a YAML file of examples shown to the agents first.

File layout::

    references:
      - kind: text            # text | image | clip
        text: "the cube sits inside the green disc, gripper open"
        label: positive       # positive | negative | null
        progress: 1.0         # optional, in [0, 1]
      - kind: image
        path: done.png        # relative to this file
        label: positive

Paths resolve relative to the file and must exist; clips are sampled to ``CLIP_FRAMES`` frames.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

CLIP_FRAMES = 8


class ReferencesError(ValueError):
    """A malformed references file; the message names the file and entry."""


def load_references(path: str | Path) -> list[dict]:
    import yaml

    p = Path(path).expanduser()
    if not p.is_file():
        raise ReferencesError(f"references file {p} not found; set curation.scorer.params.references=PATH")
    doc = yaml.safe_load(p.read_text()) or {}
    entries = doc.get("references") if isinstance(doc, dict) else None
    if not isinstance(entries, list) or not entries:
        raise ReferencesError(f"{p}: expected a non-empty list under 'references:'")
    out = []
    for i, r in enumerate(entries):
        where = f"{p} entry {i}"
        if not isinstance(r, dict) or r.get("kind") not in ("text", "image", "clip"):
            raise ReferencesError(f"{where}: kind must be text, image or clip")
        if r.get("label") not in (None, "positive", "negative"):
            raise ReferencesError(
                f"{where}: label must be positive, negative or null, got {r.get('label')!r}"
            )
        prog = r.get("progress")
        if prog is not None and not (isinstance(prog, int | float) and 0 <= prog <= 1):
            raise ReferencesError(f"{where}: progress must be a number in [0, 1], got {prog!r}")
        ref = {"kind": r["kind"], "label": r.get("label"), "progress": prog, "text": r.get("text")}
        if r["kind"] == "text":
            if not str(r.get("text") or "").strip():
                raise ReferencesError(f"{where}: a text reference needs text")
        else:
            media = (p.parent / str(r.get("path", ""))).resolve()
            if not r.get("path") or not media.is_file():
                raise ReferencesError(
                    f"{where}: media file {media} not found (paths are relative to the file)"
                )
            ref["path"] = str(media)
            ref["sha256"] = hashlib.sha256(media.read_bytes()).hexdigest()[
                :16
            ]  # provenance: content, not name
        out.append(ref)
    return out


def reference_media(ref: dict) -> list[np.ndarray]:
    """uint8 (H, W, 3) images of an image or clip reference."""
    if ref["kind"] == "image":
        from PIL import Image

        return [np.asarray(Image.open(ref["path"]).convert("RGB"))]
    if ref["kind"] == "clip":
        import av

        with av.open(ref["path"]) as c:
            frames = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
        idx = np.linspace(0, len(frames) - 1, min(CLIP_FRAMES, len(frames))).round().astype(int)
        return [frames[i] for i in idx]
    return []
