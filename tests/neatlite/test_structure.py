"""neatlite's module structure: no import cycle, no private name used across modules, and none
of the habits that hide what code does (a cache keyed by ``id()``, ``x != x`` as a NaN test,
``property(lambda ...)``, a conditional expression used as a statement).

The imports are read with ``ast`` (nothing is imported), lazy imports inside functions
included: a cycle bridged by a lazy import is still a cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "neatlite"


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def parse_package(root: Path) -> dict[str, ast.Module]:
    """Module name -> syntax tree, for every ``.py`` file under ``root``."""
    return {module_name(p, root): ast.parse(p.read_text("utf-8")) for p in root.rglob("*.py")}


def _outside_type_checking(tree: ast.Module):
    """Every node of ``tree`` except those under ``if TYPE_CHECKING:``."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return (node for node in ast.walk(tree) if id(node) not in skip)


def imports(modules: dict[str, ast.Module], package: str) -> dict[str, dict[str, set[str]]]:
    """For each module: the package modules it imports -> the names it takes from each.

    ``from pkg import sub`` counts as importing the submodule ``pkg.sub``; ``from pkg import
    Name`` as importing the package itself (its ``__init__``).
    """
    found: dict[str, dict[str, set[str]]] = {}
    for name, tree in modules.items():
        deps: dict[str, set[str]] = {}
        for node in _outside_type_checking(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == package:
                        deps.setdefault(alias.name, set())
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module.split(".")[0] != package:
                    continue
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    if sub in modules:
                        deps.setdefault(sub, set())
                    else:
                        deps.setdefault(node.module, set()).add(alias.name)
        found[name] = deps
    return found


def find_import_cycle(graph: dict[str, dict[str, set[str]]]) -> list[str] | None:
    """One import cycle, as the modules along it, or ``None``."""
    state: dict[str, int] = {}

    def visit(node: str, path: list[str]) -> list[str] | None:
        state[node] = 1
        for dep in sorted(graph.get(node, {})):
            if state.get(dep) == 1:
                return path[path.index(dep) :] + [dep]
            if not state.get(dep) and (cycle := visit(dep, path + [dep])):
                return cycle
        state[node] = 2
        return None

    for start in sorted(graph):
        if not state.get(start) and (cycle := visit(start, [start])):
            return cycle
    return None


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def private_uses(modules: dict[str, ast.Module], package: str) -> list[str]:
    """``module: name`` for each private name one package module takes from another."""
    problems = []
    graph = imports(modules, package)
    for name, tree in modules.items():
        for dep, names in graph[name].items():
            problems += [f"{name}: from {dep} import {n}" for n in sorted(names) if _private(n)]
        bound = set()  # local names bound to package modules
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for alias in node.names:
                    full = alias.name if isinstance(node, ast.Import) else ""
                    if isinstance(node, ast.ImportFrom) and node.module:
                        full = f"{node.module}.{alias.name}"
                    if full in modules and full != name:
                        bound.add(alias.asname or alias.name.split(".")[0])
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                if node.value.id in bound and _private(node.attr):
                    problems.append(f"{name}: {node.value.id}.{node.attr}")
    return problems


def hidden_habits(modules: dict[str, ast.Module]) -> list[str]:
    """``module:line what`` for each habit the module docstring names."""
    problems = []
    for name, tree in modules.items():
        for node in ast.walk(tree):
            line = f"{name}:{getattr(node, 'lineno', '?')}"
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.IfExp):
                problems.append(f"{line} a conditional expression used as a statement")
            if isinstance(node, ast.Compare) and len(node.ops) == 1:
                same = ast.dump(node.left) == ast.dump(node.comparators[0])
                if same and isinstance(node.ops[0], ast.NotEq):
                    problems.append(f"{line} x != x (use math.isnan or np.isnan)")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
                if node.func.id == "id":
                    problems.append(f"{line} id() (a cache or table keyed by object identity)")
                if node.func.id == "property" and any(
                    isinstance(arg, ast.Lambda) for arg in node.args
                ):
                    problems.append(f"{line} property(lambda ...)")
    return problems


@pytest.mark.slow
def test_neatlite_has_no_import_cycle():
    graph = imports(parse_package(PACKAGE), "neatlite")
    assert len(graph) > 25 and "neatlite.graphs" in graph["neatlite.genome"]
    assert find_import_cycle(graph) is None


@pytest.mark.slow
def test_no_neatlite_module_uses_a_private_name_of_another():
    assert private_uses(parse_package(PACKAGE), "neatlite") == []


@pytest.mark.slow
def test_neatlite_has_none_of_the_hiding_habits():
    assert hidden_habits(parse_package(PACKAGE)) == []


def test_the_checks_find_what_they_look_for(tmp_path):
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "__init__.py").write_text("from pkg.a import A\n")
    (root / "a.py").write_text("from pkg.b import _helper\n\nA = 1\n")
    (root / "b.py").write_text(
        "import pkg.c as c\n\n\ndef _helper(x):\n"
        "    from pkg import a  # a lazy import still makes a cycle\n"
        "    x = x if x != x else 0\n    x if x else None\n    return c._hidden, id(x)\n"
    )
    (root / "c.py").write_text("_hidden = property(lambda self: 1)\n")
    modules = parse_package(root)
    assert find_import_cycle(imports(modules, "pkg")) == ["pkg.a", "pkg.b", "pkg.a"]
    assert private_uses(modules, "pkg") == ["pkg.a: from pkg.b import _helper", "pkg.b: c._hidden"]
    assert sorted(p.split(" ", 1)[1] for p in hidden_habits(modules)) == [
        "a conditional expression used as a statement",
        "id() (a cache or table keyed by object identity)",
        "property(lambda ...)",
        "x != x (use math.isnan or np.isnan)",
    ]
