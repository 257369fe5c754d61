"""The package layers hold: no module imports a package above its own layer (lazy imports included), no
product or bench module imports ``train``, there is no import circle, and the utilities, ``real_robot``
and the pure cores load neither torch nor lerobot."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ars", "policy", "sim_eval", "real_robot")
# A module in a layer may import its own layer and the layers of lower rank only.
RANKS = {
    "ars.common": 0,
    "ars.data": 1,
    "ars.metrics": 1,
    "ars.vlm": 1,
    "ars.harness": 2,
    "ars.curation": 2,
    "ars.agent": 3,
    "ars.distill": 3,  # the causal progress model (a LeRobot reward model): common, data, metrics only
    "ars.scorers": 4,
    "ars.reports": 5,
    "ars.scoring": 6,
    "ars": 7,  # the package docstring/API and the thin command lines at the top of ars/
    "ars.review": 7,  # the review web application (reads runs through ars.scoring)
    "policy": 8,
    "sim_eval": 9,  # scenes, evaluators, banks, aggregation, reports: never a generator
    "sim_eval.datagen": 10,  # data generation (imports the scenes it records, never imported by them)
    "sim_eval.pipeline": 12,  # the stages and the data step, below train.py
    "sim_eval.benchmark": 12,  # the benchmark driver: data, then the grid of train.py jobs
    "sim_eval.benchmark_distill": 11,  # the distilled rows' progress model (renders, then ars.distill)
    "sim_eval.acceptance": 13,  # the GPU acceptance run: the pipeline's checks, then each real part
    "bench": 14,  # benchmarks may import every package, never train
    "train": 15,  # the entry script, on top: only tests import it
}
# real_robot stands beside the others and may use only the utilities.
REAL_ROBOT_MAY_IMPORT = ("ars.common", "real_robot")
# ... and only the real-robot evaluator (eval.kind=real_robot writes the trial session) imports it (and
# bench/, which measures the trial store).
REAL_ROBOT_IMPORTED_BY = ("sim_eval.real_robot_session",)


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            parts = p.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = p
    return out


def _entry_and_bench() -> dict[str, Path]:
    """``train`` (the entry script) and every ``bench/`` script, named as modules."""
    out = {"train": ROOT / "train.py"}
    out |= {f"bench.{p.stem}": p for p in (ROOT / "bench").glob("*.py")}
    return out


def _imports(name: str, path: Path) -> set[str]:
    """Every project module named by an import statement anywhere in the file (also inside functions)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                module = ".".join([*base, node.module] if node.module else base)
            else:
                module = node.module or ""
            found.add(module)
            found |= {f"{module}.{a.name}" for a in node.names}
    return {m for m in found if m.split(".")[0] in (*PACKAGES, "train")}


def _layer(module: str) -> str:
    parts = module.split(".")
    if parts[0] in ("ars", "sim_eval") and len(parts) > 1 and f"{parts[0]}.{parts[1]}" in RANKS:
        return f"{parts[0]}.{parts[1]}"
    return parts[0]


def test_no_module_imports_a_layer_above_its_own():
    mods = {**_modules(), **_entry_and_bench()}
    wrong = []
    for name, path in sorted(mods.items()):
        mine = _layer(name)
        for dep in sorted(_imports(name, path)):
            theirs = _layer(dep)
            if mine == "real_robot":
                if not dep.startswith(REAL_ROBOT_MAY_IMPORT):
                    wrong.append(f"{name} -> {dep} (real_robot may import only ars.common)")
            elif theirs == "real_robot":
                if name not in REAL_ROBOT_IMPORTED_BY and not name.startswith("bench."):
                    wrong.append(f"{name} -> {dep} (only {REAL_ROBOT_IMPORTED_BY} import real_robot)")
            elif theirs != mine and RANKS[theirs] >= RANKS[mine]:
                wrong.append(f"{name} [{mine}] -> {dep} [{theirs}]")
    assert not wrong, "imports against the layers:\n" + "\n".join(wrong)


def test_nothing_but_tests_imports_train():
    """train.py is the thin Hydra main on top: products and benches use sim_eval.pipeline instead."""
    wrong = [
        f"{name} -> {dep}"
        for name, path in sorted({**_modules(), **_entry_and_bench()}.items())
        for dep in _imports(name, path)
        if dep == "train" or dep.startswith("train.")
    ]
    assert not wrong, "import train (use sim_eval.pipeline):\n" + "\n".join(wrong)


def test_the_entry_script_and_benches_import_only_existing_project_modules():
    """train.py and bench/ are covered too: every project module they name exists (so the layer check of
    the packages they import is the whole story)."""
    mods = _modules()
    missing = [
        f"{name} -> {dep}"
        for name, path in sorted(_entry_and_bench().items())
        for dep in _imports(name, path)
        if dep != "train" and not any(dep == m or dep.startswith(m + ".") for m in mods)
    ]
    assert not missing, "\n".join(missing)


def _graph() -> dict[str, set[str]]:
    """module -> the project modules it imports (anywhere in the file), over packages, train.py and bench/."""
    mods = {**_modules(), **_entry_and_bench()}
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        deps = set()
        for dep in _imports(name, path):
            parts = dep.split(".")
            while parts and ".".join(parts) not in mods:
                parts.pop()  # ``from a.b import name``: the module is the longest known prefix
            if parts and ".".join(parts) != name:
                deps.add(".".join(parts))
        graph[name] = deps
    return graph


def test_no_import_circles():
    graph = _graph()
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    circles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                circles.append(" -> ".join([*path[path.index(dep) :], dep]))
            elif dep not in state:
                visit(dep, [*path, dep])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not circles, "import circles (function-level imports included):\n" + "\n".join(circles)


def test_the_layer_table_covers_every_ars_subpackage():
    subpackages = {f"ars.{p.parent.name}" for p in (ROOT / "ars").glob("*/__init__.py")}
    assert subpackages <= set(RANKS), sorted(subpackages - set(RANKS))
    top = sorted(p.stem for p in (ROOT / "ars").glob("*.py"))
    assert len(top) <= 5, f"ars/ should keep only a handful of modules at its top, found {top}"


def _loaded_heavy(imports: list[str]) -> list[str]:
    code = (
        "import importlib, sys\n"
        f"for m in {imports!r}: importlib.import_module(m)\n"
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules} & {'torch', 'lerobot'})))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout.split()


def _all_under(pkg: str) -> list[str]:
    names = (n for n in _modules() if n == pkg or n.startswith(pkg + "."))
    return sorted(n for n in names if not n.endswith("__main__"))


@pytest.mark.parametrize(
    "what",
    ["utilities", "real_robot", "pure cores", "public API"],
)
def test_light_imports_load_neither_torch_nor_lerobot(what):
    imports = {
        "utilities": _all_under("ars.common"),
        "real_robot": _all_under("real_robot"),
        "pure cores": [*_all_under("ars.harness"), *_all_under("ars.metrics"), *_all_under("ars.curation")],
        "public API": ["ars"],
    }[what]
    assert imports
    assert _loaded_heavy(imports) == [], f"importing the {what} loaded torch/lerobot"


def test_public_api_resolves_every_name_lazily():
    import ars

    for name in ars.__all__:
        assert getattr(ars, name) is not None, name
    from ars import RuleConfig, Trajectory, make_scorer, open_session, select

    assert callable(open_session) and callable(make_scorer) and callable(select)
    assert (
        Trajectory.__module__ == "ars.data.trajectory" and RuleConfig.__module__ == "ars.curation.rule_config"
    )
    with pytest.raises(AttributeError, match="public names: "):
        ars.no_such_name  # noqa: B018
