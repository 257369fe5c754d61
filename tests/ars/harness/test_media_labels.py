"""Tiles and clips carry the same labels as drawing each one with PIL on the frame."""

import numpy as np
import pytest
from PIL import Image, ImageDraw

from ars.harness import media


def drawn_with_pil(img: np.ndarray, text: str) -> np.ndarray:
    im = Image.fromarray(img)
    d = ImageDraw.Draw(im)
    box = d.textbbox((0, 0), text)
    d.rectangle((0, 0, box[2] + 3, box[3] + 3), fill=(0, 0, 0))
    d.text((2, 1), text, fill=(255, 255, 0))
    return np.asarray(im)


@pytest.mark.parametrize("size", [(40, 60), (9, 12), (256, 256)])
def test_tile_and_clip_pixels_match_pil_drawing(size):
    rng = np.random.default_rng(1)
    frames = rng.integers(0, 256, size=(5, *size, 3), dtype=np.uint8)
    before = frames.copy()
    indices = [0, 7, 42, 519, 123456]
    tile = media.tile(frames, indices, max_side=10_000)
    cells = [drawn_with_pil(f, f"f{i}") for f, i in zip(frames, indices, strict=True)]
    h, w = size
    for k, cell in enumerate(cells):
        r, c = divmod(k, 3)
        assert np.array_equal(tile[r * h : (r + 1) * h, c * w : (c + 1) * w], cell)
    assert not tile[h:, 2 * w :].any()  # the empty sixth cell stays black
    for got, want in zip(media.clip(frames, indices, max_side=10_000), cells, strict=True):
        assert np.array_equal(got, want)
    assert np.array_equal(frames, before)  # the input frames are not drawn on
