"""The evaluate stage: the evaluation kinds (``eval.kind``) and what each one reads of the ``eval`` group.

Each kind is a module with ``run(cfg, run_dir) -> dict`` (the evaluate stage's report entry), imported
when the stage runs, a light check of its keys (:func:`validate`, with the rest of the config, before
anything runs) and a check of its input files (:func:`check_inputs`, after the data step, which may
write them, and before the first stage: a bad ``eval.bank`` is refused before curation and training, not
after). The keys of ``eval`` that a kind does not read are refused when they are set (``eval.bank`` or
``eval.results`` under ``eval.kind=libero`` would otherwise be silently ignored).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ars.common.config import ConfigError
from ars.common.registry import Registry


@dataclass(frozen=True)
class EvalKind:
    """An evaluator: ``module`` has ``run(cfg, run_dir)``; ``validate(cfg)`` checks its own keys (no
    simulator is imported; None: the group's common checks in ``sim_eval.run_config`` cover them);
    ``inputs(cfg)`` loads its input files (None: it has none); ``unused`` are the optional ``eval.*`` keys
    it never reads, refused when not null."""

    module: str
    validate: Callable[[Any], None] | None = None
    inputs: Callable[[Any], None] | None = None
    unused: tuple[str, ...] = ()


def _maniskill_inputs(cfg: Any) -> None:
    from sim_eval.eval_inputs import EvalInputs
    from sim_eval.maniskill.stage import eval_states

    eval_states(EvalInputs.of(cfg))  # loads and checks eval.bank (BankError naming the file and the fix)


def _libero(cfg: Any) -> None:
    from sim_eval.libero.settings import from_eval

    from_eval(cfg.eval)  # suite, tasks, rollouts, steps, videos, image size, block: checked by the settings
    lib = cfg.eval.libero
    for key in ("workers", "every"):  # the stage's own keys, not the simulator's settings
        if lib[key] < 1:
            raise ConfigError(f"eval.libero.{key} must be >= 1, got {lib[key]}")


def _real_robot(cfg: Any) -> None:
    from sim_eval.real_robot_session import validate

    validate(cfg)


EVAL_KINDS: Registry[EvalKind] = Registry("evaluation kind", "eval.kind")
EVAL_KINDS.register("maniskill", EvalKind("sim_eval.maniskill.stage", inputs=_maniskill_inputs))
EVAL_KINDS.register(
    "libero",
    EvalKind("sim_eval.libero.stage", _libero, unused=("bank", "results")),  # eval.libero.results instead
)
EVAL_KINDS.register(
    "real_robot", EvalKind("sim_eval.real_robot_session", _real_robot, unused=("bank", "results"))
)


def validate(cfg: Any) -> None:
    """Check the keys of the chosen ``eval.kind``; raise ConfigError naming the key."""
    e = cfg.eval
    kind = EVAL_KINDS.get(e.kind)
    for key in kind.unused:
        if e.get(key) is not None:
            readers = ", ".join(n for n in EVAL_KINDS.names() if key not in EVAL_KINDS.get(n).unused)
            hint = " (LIBERO writes its results under eval.libero.results)" if e.kind == "libero" else ""
            raise ConfigError(
                f"eval.{key}={e[key]!r} is not read by eval.kind={e.kind} (only by {readers}); "
                f"remove it{hint}"
            )
    if kind.validate is not None:
        kind.validate(cfg)


def check_inputs(cfg: Any) -> None:
    """Load the chosen kind's input files (the ManiSkill bank); raise its named error."""
    kind = EVAL_KINDS.get(cfg.eval.kind)
    if kind.inputs is not None:
        kind.inputs(cfg)


def run(cfg: Any, run_dir: Any) -> dict[str, Any]:
    """The evaluate stage on a composed config: the evaluator of ``eval.kind`` rolls out the run's
    checkpoints, given the stage's :class:`~sim_eval.eval_inputs.EvalInputs`; returns the report entry."""
    import importlib

    from sim_eval.eval_inputs import EvalInputs

    inputs = EvalInputs.of(cfg)
    return importlib.import_module(EVAL_KINDS.get(inputs.eval.kind).module).run(inputs, run_dir)
