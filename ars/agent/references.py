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
from typing import Any

import numpy as np

from ars.common.errors import ArsError
from ars.common.yaml_file import read_yaml

CLIP_FRAMES = 8


class ReferencesError(ArsError, ValueError):
    """A malformed references file; the message names the file and entry."""


KINDS = ("text", "image", "clip")
LABELS = (None, "positive", "negative")
FIELDS = ("kind", "text", "label", "progress", "path")


def _check_fields(where: str, r: Any) -> None:
    """Kind, label, progress and text of one entry; raises ReferencesError naming the entry and value."""
    if not isinstance(r, dict):
        raise ReferencesError(f"{where}: expected a mapping with kind: text|image|clip, got {r!r}")
    unknown = sorted(str(k) for k in r if k not in FIELDS)
    if unknown:
        raise ReferencesError(f"{where}: unknown key(s) {unknown}; an entry takes: {', '.join(FIELDS)}")
    if r.get("kind") not in KINDS:
        raise ReferencesError(f"{where}: kind must be text, image or clip, got {r.get('kind')!r}")
    if r.get("label") not in LABELS:
        raise ReferencesError(f"{where}: label must be positive, negative or null, got {r.get('label')!r}")
    prog = r.get("progress")
    if prog is not None and (
        isinstance(prog, bool) or not (isinstance(prog, int | float) and 0 <= prog <= 1)
    ):
        raise ReferencesError(f"{where}: progress must be a number in [0, 1], got {prog!r}")
    for key in ("text", "path"):
        if r.get(key) is not None and not isinstance(r[key], str):
            raise ReferencesError(f"{where}: {key} must be a string, got {r[key]!r}")


def _entry(p: Path, i: int, r: Any) -> dict:
    """One checked reference; media paths resolve relative to the file ``p``."""
    where = f"{p} entry {i}"
    _check_fields(where, r)
    ref = {"kind": r["kind"], "label": r.get("label"), "progress": r.get("progress"), "text": r.get("text")}
    if r["kind"] == "text":
        if not str(r.get("text") or "").strip():
            raise ReferencesError(f"{where}: a text reference needs text")
        return ref
    media = (p.parent / str(r.get("path", ""))).resolve()
    if not r.get("path") or not media.is_file():
        raise ReferencesError(f"{where}: media file {media} not found (paths are relative to the file)")
    ref["path"] = str(media)
    ref["sha256"] = hashlib.sha256(media.read_bytes()).hexdigest()[:16]  # provenance: content, not name
    return ref


def load_references(path: str | Path) -> list[dict]:
    """The checked entries of a references file; ReferencesError names the file, the entry and the fix."""
    p = Path(path).expanduser()
    if not p.is_file():
        raise ReferencesError(f"references file {p} not found; set curation.scorer.params.references=PATH")
    doc = read_yaml(p, ReferencesError, f"references file {p}") or {}
    entries = doc.get("references") if isinstance(doc, dict) else None
    if not isinstance(entries, list) or not entries:
        got = (
            f"{type(doc).__name__} at the top"
            if not isinstance(doc, dict)
            else (f"references: {entries!r}" if "references" in doc else "no references: key")
        )
        raise ReferencesError(
            f"{p}: expected a non-empty list under 'references:' (layout: ars/agent/references.py), got {got}"
        )
    return [_entry(p, i, r) for i, r in enumerate(entries)]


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
