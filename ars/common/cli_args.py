"""``key=value`` command-line arguments for the module CLIs (``python -m ars.curation ...``).

Each CLI declares its keys; unknown keys, missing required keys and unparsable values exit with one line
that names the key and what is accepted.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any

_REQUIRED = object()


class ArgError(ValueError):
    pass


@dataclass(frozen=True)
class Arg:
    type: type
    default: Any = _REQUIRED
    help: str = ""
    choices: tuple[str, ...] | None = None

    @property
    def required(self) -> bool:
        return self.default is _REQUIRED


def _convert(key: str, raw: str, spec: Arg) -> Any:
    if spec.type is bool:
        low = raw.strip().lower()
        if low in ("true", "1", "yes"):
            return True
        if low in ("false", "0", "no"):
            return False
        raise ArgError(f"{key}={raw!r} is not a boolean; use true or false")
    try:
        value = spec.type(raw)
    except ValueError:
        raise ArgError(f"{key}={raw!r} is not a valid {spec.type.__name__}") from None
    if spec.choices is not None and value not in spec.choices:
        raise ArgError(f"{key}={raw!r} is unknown; choose one of: {', '.join(spec.choices)}")
    return value


def parse(argv: list[str], spec: dict[str, Arg]) -> dict[str, Any]:
    """Parse ``key=value`` tokens against ``spec``; raises ArgError with a message naming the key."""
    out: dict[str, Any] = {}
    for tok in argv:
        if "=" not in tok:
            raise ArgError(f"argument {tok!r} is not key=value; known keys: {', '.join(spec)}")
        key, raw = tok.split("=", 1)
        if key not in spec:
            raise ArgError(f"unknown key {key!r}; known keys: {', '.join(spec)}")
        if key in out:
            raise ArgError(f"key {key!r} given twice")
        out[key] = _convert(key, raw, spec[key])
    for key, s in spec.items():
        if key not in out:
            if s.required:
                raise ArgError(f"missing required key {key}= ({s.help})")
            out[key] = s.default
    return out


def parse_or_exit(argv: list[str], spec: dict[str, Arg], usage: str) -> dict[str, Any]:
    """Like :func:`parse`, but prints usage and the error and exits with status 2."""
    if any(a in ("-h", "--help") for a in argv):
        print(usage)
        for key, s in spec.items():
            default = "required" if s.required else f"default {s.default!r}"
            print(f"  {key}=  {s.help} ({default})")
        sys.exit(0)
    try:
        return parse(argv, spec)
    except ArgError as e:
        print(f"error: {e}\nusage: {usage}", file=sys.stderr)
        sys.exit(2)


def split_own(argv: list[str], own_keys: tuple[str, ...]) -> tuple[dict[str, str], list[str]]:
    """Split ``key=value`` tokens into this CLI's own keys and the rest (Hydra overrides), in order."""
    own: dict[str, str] = {}
    rest: list[str] = []
    for tok in argv:
        key, sep, value = tok.partition("=")
        if sep and key in own_keys:
            own[key] = value
        else:
            rest.append(tok)
    return own, rest
