"""Frame-index labels ("f123") for media: each text is drawn once with PIL and then pasted as pixels.

A label is yellow text in PIL's default font on a black box in the top-left corner of a frame. Drawing
it through PIL for every frame of every tile cost more than decoding the frames (each new ``ImageDraw``
loads the default font again, ~1 ms), so the font is loaded once and each text's box is rendered once (on
black, as it would be on the frame: the box is opaque and the text lies inside it) and copied in.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=1)
def _font():
    from PIL import ImageFont

    return ImageFont.load_default()  # what an ImageDraw without a font uses


@lru_cache(maxsize=4096)
def label_patch(text: str) -> np.ndarray:
    """The label box for ``text``: uint8 (h, w, 3), read-only, black with the text at (2, 1)."""
    from PIL import Image, ImageDraw

    font = _font()
    box = font.getbbox(text)
    im = Image.new("RGB", (box[2] + 4, box[3] + 4), (0, 0, 0))  # the box spans (0, 0)..(x1 + 3, y1 + 3)
    ImageDraw.Draw(im).text((2, 1), text, fill=(255, 255, 0), font=font)
    patch = np.array(im)
    patch.flags.writeable = False
    return patch


def paste_label(img: np.ndarray, text: str) -> None:
    """Draw the label for ``text`` into ``img`` (H, W, 3) uint8 in place, clipped to the image."""
    patch = label_patch(text)
    h, w = min(patch.shape[0], img.shape[0]), min(patch.shape[1], img.shape[1])
    img[:h, :w] = patch[:h, :w]
