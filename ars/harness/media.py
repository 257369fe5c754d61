"""Media for ``inspect_visual``: crops, labelled image tiles and clips from decoded frames (numpy + PIL).

A tile is one image: the sampled frames in a grid, each labelled with its original frame index, scaled
so the whole tile fits ``max_side`` pixels. A clip is the sampled frames themselves, each at most
``max_side`` on its longer side (the client sends them as an image sequence).
"""

from __future__ import annotations

import math

import numpy as np

from ars.harness.labels import paste_label


def crop(frames: np.ndarray, box: tuple[float, float, float, float] | None) -> np.ndarray:
    """``frames`` (N, H, W, 3) cut to the normalised box (x0, y0, x1, y1); at least one pixel each way."""
    if box is None:
        return frames
    h, w = frames.shape[1:3]
    x0, y0, x1, y1 = box
    c0, c1 = int(math.floor(x0 * w)), max(int(math.ceil(x1 * w)), int(math.floor(x0 * w)) + 1)
    r0, r1 = int(math.floor(y0 * h)), max(int(math.ceil(y1 * h)), int(math.floor(y0 * h)) + 1)
    return frames[:, r0:r1, c0:c1]


def _resize(img: np.ndarray, scale: float) -> np.ndarray:
    if scale >= 1:
        return img
    from PIL import Image

    h, w = img.shape[:2]
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    return np.asarray(Image.fromarray(img).resize(size, Image.BILINEAR))


def tile(frames: np.ndarray, indices: list[int], max_side: int) -> np.ndarray:
    """One (rows*h, cols*w, 3) uint8 image of the frames in a near-square grid, labelled "f<index>"."""
    n = len(frames)
    cols = math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    h, w = frames.shape[1:3]
    scale = min(1.0, max_side / max(rows * h, cols * w))
    cells = (_resize(f, scale) for f in frames)
    first = next(cells)
    ch, cw = first.shape[:2]
    out = np.zeros((rows * ch, cols * cw, 3), dtype=np.uint8)
    for k, (cell, i) in enumerate(zip((first, *cells), indices, strict=True)):
        r, c = divmod(k, cols)
        view = out[r * ch : (r + 1) * ch, c * cw : (c + 1) * cw]
        view[...] = cell
        paste_label(view, f"f{i}")
    return out


def clip(frames: np.ndarray, indices: list[int], max_side: int) -> list[np.ndarray]:
    """The frames, each labelled and scaled to at most ``max_side`` pixels on its longer side."""
    h, w = frames.shape[1:3]
    scale = min(1.0, max_side / max(h, w))
    out = []
    for f, i in zip(frames, indices, strict=True):
        img = np.array(_resize(f, scale))  # a copy: the caller's frames (maybe cached) stay untouched
        paste_label(img, f"f{i}")
        out.append(img)
    return out
