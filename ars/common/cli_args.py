"""``key=value`` command-line arguments for the module CLIs (``python -m ars.curation ...``).

Each CLI declares its keys; unknown keys, missing required keys, a key given twice and unparsable values
are refused with one line that names the key and what is accepted. A boolean takes one of
:data:`TRUE_WORDS` or :data:`FALSE_WORDS` (any case); anything else is an error, never false.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any, NoReturn

from ars.common.errors import ArsError

_REQUIRED = object()

BOOL_SPELLINGS = ("true", "false", "1", "0", "yes", "no")  # in pairs: true, then false
TRUE_WORDS = BOOL_SPELLINGS[0::2]
FALSE_WORDS = BOOL_SPELLINGS[1::2]


class ArgError(ArsError, ValueError):
    """A bad ``key=value`` argument; the message names the key, the value and what is accepted."""


@dataclass(frozen=True)
class Arg:
    type: type
    default: Any = _REQUIRED
    help: str = ""
    choices: tuple[str, ...] | None = None

    @property
    def required(self) -> bool:
        return self.default is _REQUIRED


def parse_bool(key: str, raw: str) -> bool:
    """``raw`` as a boolean; raises ArgError listing the accepted spellings for anything else."""
    low = raw.strip().lower()
    if low in TRUE_WORDS:
        return True
    if low in FALSE_WORDS:
        return False
    raise ArgError(
        f"{key}={raw!r} is not a boolean; use one of: {', '.join(BOOL_SPELLINGS)} (e.g. {key}=true)"
    )


def int_list(key: str, raw: str, minimum: int | None = None, example: str = "0,1,2") -> list[int]:
    """``key=1,2,3`` -> [1, 2, 3]: at least one integer, each >= ``minimum`` when given; else ArgError
    naming the key, the value and an ``example``."""
    try:
        out = [int(x) for x in raw.split(",") if x.strip()]
    except ValueError:
        raise ArgError(f"{key}={raw!r}: use comma-separated integers, e.g. {key}={example}") from None
    if not out or (minimum is not None and any(x < minimum for x in out)):
        floor = "" if minimum is None else f" >= {minimum}"
        raise ArgError(f"{key}={raw!r}: need at least one integer{floor}, e.g. {key}={example}")
    return out


def _convert(key: str, raw: str, spec: Arg) -> Any:
    if spec.type is bool:
        return parse_bool(key, raw)
    try:
        value = spec.type(raw)
    except ValueError:
        raise ArgError(f"{key}={raw!r} is not a valid {spec.type.__name__}") from None
    if spec.choices is not None and value not in spec.choices:
        raise ArgError(f"{key}={raw!r} is unknown; choose one of: {', '.join(spec.choices)}")
    return value


def _given_twice(key: str, first: str, second: str) -> ArgError:
    return ArgError(f"key {key!r} given twice ({key}={first}, then {key}={second}); give it once")


def parse(argv: list[str], spec: dict[str, Arg]) -> dict[str, Any]:
    """Parse ``key=value`` tokens against ``spec``; raises ArgError with a message naming the key."""
    raw_of: dict[str, str] = {}
    out: dict[str, Any] = {}
    for tok in argv:
        if "=" not in tok:
            raise ArgError(f"argument {tok!r} is not key=value; known keys: {', '.join(spec)}")
        key, raw = tok.split("=", 1)
        if key not in spec:
            raise ArgError(f"unknown key {key!r}; known keys: {', '.join(spec)}")
        if key in raw_of:
            raise _given_twice(key, raw_of[key], raw)
        raw_of[key] = raw
        out[key] = _convert(key, raw, spec[key])
    for key, s in spec.items():
        if key not in out:
            if s.required:
                raise ArgError(f"missing required key {key}= ({s.help})")
            out[key] = s.default
    return out


def _exit_with(error: ArgError, usage: str | None) -> NoReturn:
    print(f"error: {error}" + (f"\nusage: {usage}" if usage else ""), file=sys.stderr)
    sys.exit(2)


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
        _exit_with(e, usage)


def check_once(overrides: list[str]) -> None:
    """Refuse a Hydra override key given twice (``ray=local ray=cluster``): Hydra keeps the last one
    silently. ``+`` / ``~`` prefixes name the same key. Raises ArgError naming the key and both values."""
    seen: dict[str, str] = {}
    for tok in overrides:
        key, sep, value = tok.partition("=")
        key = key.lstrip("+~")
        if not sep:
            continue
        if key in seen:
            raise _given_twice(key, seen[key], value)
        seen[key] = value


def split_own_strict(argv: list[str], own_keys: tuple[str, ...]) -> tuple[dict[str, str], list[str]]:
    """Split ``key=value`` tokens into this CLI's own keys and the rest (Hydra overrides), in order.
    Raises ArgError when an own key is given twice."""
    own: dict[str, str] = {}
    rest: list[str] = []
    for tok in argv:
        key, sep, value = tok.partition("=")
        if sep and key in own_keys:
            if key in own:
                raise _given_twice(key, own[key], value)
            own[key] = value
        else:
            rest.append(tok)
    return own, rest


def split_own(argv: list[str], own_keys: tuple[str, ...]) -> tuple[dict[str, str], list[str]]:
    """:func:`split_own_strict` for entry points: an own key given twice prints the error and exits with
    status 2 (like :func:`parse_or_exit`), so no command reads only the last of two values."""
    try:
        return split_own_strict(argv, own_keys)
    except ArgError as e:
        _exit_with(e, None)


def split_parse(argv: list[str], spec: dict[str, Arg]) -> tuple[dict[str, Any], list[str]]:
    """Own keys of ``spec`` parsed and checked as :func:`parse` does (types, booleans, defaults, a key
    given twice), and the remaining tokens (Hydra overrides) in order. Raises ArgError."""
    own, rest = split_own_strict(argv, tuple(spec))
    return parse([f"{k}={v}" for k, v in own.items()], spec), rest
