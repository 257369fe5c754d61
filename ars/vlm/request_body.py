"""The JSON body of a chat request, with its images spliced in rather than escaped.

An ARS request carries every image of the conversation so far as a ``data:`` URL (~260 kB for one
256x256 PNG), and re-sends them on every turn. ``json.dumps`` scans each of those characters for
escaping, about 1 ms per image on the development machine, which made a 256-way batch CPU-bound in the
client (``bench/bench_vlm_batch.py``). Base64 text never needs JSON escaping, so URLs made by
``ars.vlm.messages.encode_image`` are marked (``DataURL``) and copied into the serialised body verbatim.
Any other string, a plain-``str`` URL included, is serialised by ``json`` as usual.
"""

from __future__ import annotations

import json
import re
import secrets
from typing import Any


class DataURL(str):
    """A ``data:<mime>;base64,<base64>`` URL built by this package: JSON-safe without escaping."""

    __slots__ = ()


def encode_body(body: dict[str, Any]) -> bytes:
    """UTF-8 JSON of ``body`` (a chat completion request), equal to what ``json.loads`` reads back.

    ``DataURL`` strings anywhere in it are replaced by placeholders for ``json.dumps`` and put back
    unescaped; the placeholders carry a per-call random tag, so no text of the request can collide.
    A NaN or infinity raises ValueError (JSON has none; openai's encoder refuses them too).
    """
    urls: list[str] = []
    tag = secrets.token_hex(8)

    def swap(x: Any) -> Any:
        if isinstance(x, DataURL):
            urls.append(x)
            return f"{tag}:{len(urls) - 1}"
        if isinstance(x, dict):
            return {k: swap(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [swap(v) for v in x]
        return x

    text = json.dumps(swap(body), ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    if urls:
        text = re.sub(f'"{tag}:(\\d+)"', lambda m: f'"{urls[int(m.group(1))]}"', text)
    return text.encode("utf-8")
