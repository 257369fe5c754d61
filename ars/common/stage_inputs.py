"""The base of every stage's typed inputs: the groups of the config a stage owns, and the few shared keys
it needs, named (``CurateInputs``, ``TrainInputs``, ``EvalInputs``).

A stage never receives the whole config: its ``run(cfg, run_dir)`` builds its inputs with ``of(cfg)``,
the one place where a key read by two stages (``curation.horizon``, the chunk H the policy is trained and
evaluated on) is taken from its group and passed on under its own name. The fields hold the schema's typed
groups (Hydra structured configs, ``ars.common.config``); ``get`` and ``[]`` read a field the way helpers
written against a config do, so a helper accepts the inputs of any stage that carries what it reads.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any


class StageInputs:
    """Mixin of the stages' frozen input dataclasses: read access like a config's, nothing else."""

    def get(self, key: str, default: Any = None) -> Any:
        return getattr(self, key, default)

    def __getitem__(self, key: str) -> Any:
        if key not in self.keys():
            raise KeyError(f"{type(self).__name__} has no {key!r}; it carries {', '.join(self.keys())}")
        return getattr(self, key)

    def __contains__(self, key: object) -> bool:
        return key in self.keys()

    def keys(self) -> tuple[str, ...]:
        return tuple(f.name for f in fields(self))  # type: ignore[arg-type]
