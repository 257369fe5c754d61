"""The chat request body: images spliced in unescaped, everything else exactly as ``json`` writes it."""

import json

import numpy as np

from ars.vlm.messages import encode_image, image_part
from ars.vlm.request_body import DataURL, encode_body


def test_the_body_reads_back_equal_with_images_text_and_unicode():
    frame = np.arange(48, dtype=np.uint8).reshape(4, 4, 3)
    part = image_part(frame)
    assert isinstance(part["image_url"]["url"], DataURL)
    body = {
        "model": "m",
        "messages": [
            {"role": "user", "content": [{"type": "text", "text": 'quote " slash \\ é ✓'}, part, part]},
            {"role": "tool", "tool_call_id": "c1", "content": "frames 3..9"},
        ],
        "tools": ({"type": "function", "function": {"name": "f", "parameters": {}}},),
        "max_tokens": 8,
    }
    raw = encode_body(body)
    assert json.loads(raw) == json.loads(json.dumps(body))
    assert raw.count(part["image_url"]["url"].encode()) == 2  # verbatim, once per occurrence


def test_a_text_that_looks_like_a_placeholder_is_left_alone():
    url = encode_image(np.zeros((2, 2, 3), np.uint8))
    body = {"messages": [{"content": [{"text": "0123456789abcdef:0"}, {"image_url": {"url": url}}]}]}
    assert json.loads(encode_body(body)) == json.loads(json.dumps(body))


def test_plain_strings_are_escaped_as_usual():
    body = {"messages": [{"content": 'data:image/png;base64,"injected"'}]}
    assert json.loads(encode_body(body)) == body
