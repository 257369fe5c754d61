"""The one registry style of every extension point: scorers, selection rules, policies, stages, evaluation
kinds, benchmark methods.

A :class:`Registry` maps a name to an entry: an object, or a ``"module:attribute"`` string imported on
first use (so naming a heavy entry, a simulator or a VLM client, costs nothing until it is chosen). An
entry may carry tags (``"vlm"``: the scorer queries the top-level ``vlm`` endpoint), so the registry is
the single source of its names and of every subset of them. Asking for an unknown name raises
:class:`UnknownName` with the config key and the known names; a plugin adds its own entry with
:meth:`Registry.register` before the config is checked.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from ars.common.errors import ArsError

_MISSING = object()


class UnknownName(ArsError, KeyError):
    """A name no registry entry has; the message names the key and the known names."""

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class _Entry:
    target: Any  # the object (None until a lazy entry is first used)
    lazy: str | None  # "module:attribute" to import on first use
    tags: frozenset[str]


class Registry[T]:
    """Named entries of one extension point, in registration order.

    Args:
        what: the kind of entry in messages, singular ("scorer", "selection rule").
        key: the config key that names an entry ("curation.scorer.name"), quoted in errors.
        plural: the plural of ``what`` in messages (default: ``what`` + "s").
        error: the :class:`UnknownName` subclass an unknown name raises.
    """

    def __init__(
        self, what: str, key: str, plural: str | None = None, error: type[UnknownName] | None = None
    ) -> None:
        self.what = what
        self.error = error or UnknownName
        self.key = key
        self.plural = plural or f"{what}s"
        self._entries: dict[str, _Entry] = {}

    def register(
        self, name: str, target: T | None = None, *, lazy: str | None = None, tags: tuple[str, ...] = ()
    ) -> Any:
        """Add ``name``: ``register(name, obj)``, ``register(name, lazy="pkg.module:attr")`` (an attribute,
        or with no ``:attr`` the module itself, imported on first use), or as a decorator
        ``@REGISTRY.register(name)``. Registering a name twice replaces its entry (a plugin may override a
        built-in one on purpose)."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"a {self.what} needs a non-empty name, got {name!r}")
        if lazy is not None:
            if target is not None:
                raise ValueError(f"{self.what} {name!r}: give an object or lazy='module[:attribute]'")
            self._entries[name] = _Entry(None, lazy, frozenset(tags))
            return None
        if target is None:

            def decorate(obj: T) -> T:
                self._entries[name] = _Entry(obj, None, frozenset(tags))
                return obj

            return decorate
        self._entries[name] = _Entry(target, None, frozenset(tags))
        return target

    def names(self, tag: str | None = None) -> tuple[str, ...]:
        """Known names in registration order; with ``tag``, only the entries carrying it."""
        return tuple(n for n, e in self._entries.items() if tag is None or tag in e.tags)

    def check(self, name: Any) -> str:
        """``name`` if it is registered, else :class:`UnknownName` naming the key and the choices."""
        if not isinstance(name, str) or name not in self._entries:
            known = ", ".join(sorted(self._entries))
            raise self.error(f"{self.key}={name!r}: unknown {self.what}; known {self.plural}: {known}")
        return name

    def get(self, name: Any, default: Any = _MISSING) -> T:
        """The entry of ``name``, importing a lazy one on first use; ``default`` (if given) for an unknown
        name instead of :class:`UnknownName`."""
        if default is not _MISSING and name not in self._entries:
            return default
        entry = self._entries[self.check(name)]
        if entry.lazy is not None:
            module, _, attr = entry.lazy.partition(":")
            obj = importlib.import_module(module)
            if attr:
                obj = getattr(obj, attr)
            self._entries[name] = _Entry(obj, None, entry.tags)
            return obj
        return entry.target

    # The mapping protocol, so tests can add a test double with ``monkeypatch.setitem(REGISTRY, name, obj)``.
    def __getitem__(self, name: str) -> T:
        return self.get(name)

    def __setitem__(self, name: str, target: T) -> None:
        self.register(name, target)

    def __delitem__(self, name: str) -> None:
        del self._entries[self.check(name)]

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.what!r}: {', '.join(self._entries)})"
