"""One error family: every exception class the project defines derives from ``ars.common.errors.ArsError``
(read from the source, so no simulator or model is imported), except the control-flow signals that never
reach a user; and the entry point catches that base once."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ars", "policy", "sim_eval", "real_robot")
BUILTIN = {"Exception", "ValueError", "RuntimeError", "KeyError", "TypeError", "OSError", "LookupError"}
BUILTIN |= {"FileNotFoundError", "ArithmeticError", "IndexError", "AttributeError", "NotImplementedError"}
# Raised and caught inside one module to steer a loop or a report; never shown to a user as an error.
SIGNALS = {"Rejected", "Failed", "Skipped"}


def _classes() -> dict[str, tuple[str, list[str]]]:
    """class name -> (file, names of its bases), over every product module."""
    out: dict[str, tuple[str, list[str]]] = {}
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            for node in ast.walk(ast.parse(p.read_text())):
                if isinstance(node, ast.ClassDef):
                    bases = [
                        b.attr if isinstance(b, ast.Attribute) else getattr(b, "id", "") for b in node.bases
                    ]
                    out.setdefault(node.name, (str(p.relative_to(ROOT)), bases))
    return out


def _is_exception(name: str, classes: dict, seen: frozenset = frozenset()) -> bool:
    if name in BUILTIN or name == "ArsError":
        return True
    if name not in classes or name in seen:
        return False
    return any(_is_exception(b, classes, seen | {name}) for b in classes[name][1])


def _derives_from_base(name: str, classes: dict, seen: frozenset = frozenset()) -> bool:
    if name == "ArsError":
        return True
    if name not in classes or name in seen:
        return False
    return any(_derives_from_base(b, classes, seen | {name}) for b in classes[name][1])


def test_every_named_error_derives_from_ars_error():
    classes = _classes()
    errors = [n for n in classes if n not in SIGNALS and n != "ArsError" and _is_exception(n, classes)]
    assert len(errors) > 40  # the family as it stands; a parse that finds none would pass vacuously
    outside = [f"{classes[n][0]}: {n}" for n in sorted(errors) if not _derives_from_base(n, classes)]
    assert not outside, "named errors outside the family (derive them from ArsError):\n" + "\n".join(outside)


def test_named_errors_keep_their_builtin_kind():
    from ars.common.config import ConfigError
    from ars.common.errors import ArsError, MissingInput
    from ars.scorers import UnknownScorer

    assert issubclass(ConfigError, ArsError) and issubclass(ConfigError, ValueError)
    assert issubclass(MissingInput, FileNotFoundError)
    assert issubclass(UnknownScorer, KeyError)
    assert str(UnknownScorer("no scorer 'x'")) == "no scorer 'x'"  # not KeyError's quoted repr


def test_the_pipeline_catches_the_base_once():
    """sim_eval.pipeline.main has one handler for named errors, and it names ArsError."""
    tree = ast.parse((ROOT / "sim_eval" / "pipeline.py").read_text())
    main = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main")
    handlers = [h for n in ast.walk(main) if isinstance(n, ast.Try) for h in n.handlers]
    caught = [ast.unparse(h.type) for h in handlers]
    assert caught == ["ArsError", "KeyboardInterrupt"], caught
