"""qlearn's module structure: no import cycle, no private name imported across modules, and none
of the habits issue 12 removed (property one-liners, conditional-expression statements).

Every import counts, at module level or inside a function, under ``TYPE_CHECKING`` or not: a
cycle bridged by a lazy import is still a cycle.
"""

import ast
from pathlib import Path

import pytest

import qlearn

PACKAGE = Path(qlearn.__file__).parent


def modules() -> dict[str, ast.Module]:
    return {p.stem: ast.parse(p.read_text(encoding="utf-8")) for p in PACKAGE.glob("*.py")}


def qlearn_imports(tree: ast.Module) -> list[tuple[str, str | None]]:
    """(module, imported name or None) for every ``qlearn`` import in the tree."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("qlearn."):
                    found.append((alias.name.split(".")[1], None))
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "qlearn":  # from qlearn import checks: a module
                found += [(alias.name, None) for alias in node.names]
            elif node.module.startswith("qlearn."):
                module = node.module.split(".")[1]
                found += [(module, alias.name) for alias in node.names]
    return found


def import_graph() -> dict[str, set[str]]:
    trees = modules()
    return {
        name: {m for m, _ in qlearn_imports(tree) if m in trees}
        for name, tree in trees.items()
        if name != "__init__"
    }


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A list of modules forming a cycle, or None (depth-first search)."""
    state: dict[str, int] = {}  # 1 on the current path, 2 finished
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_qlearn_has_no_import_cycle():
    graph = import_graph()
    assert {"learner", "storage", "history", "loop", "plots"} <= set(graph)
    assert find_cycle(graph) is None, find_cycle(graph)


@pytest.mark.slow
def test_no_module_imports_a_private_name_or_a_private_module():
    for name, tree in modules().items():
        for module, imported in qlearn_imports(tree):
            assert not module.startswith("_"), f"{name}.py imports private module qlearn.{module}"
            assert imported is None or not imported.startswith("_"), (
                f"{name}.py imports private name {imported} from qlearn.{module}"
            )


def test_no_private_attribute_of_another_object_is_read():
    """``obj._name`` only on ``self`` or ``cls`` (a module reads its own objects' state)."""
    for name, tree in modules().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
                if node.attr.startswith("__"):
                    continue
                owner = node.value
                assert isinstance(owner, ast.Name) and owner.id in ("self", "cls"), (
                    f"{name}.py line {node.lineno} reads {ast.unparse(node)}"
                )


@pytest.mark.slow
def test_no_lambda_properties_and_no_conditional_expression_statements():
    for name, tree in modules().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "property":
                assert not any(isinstance(a, ast.Lambda) for a in node.args), (
                    f"{name}.py line {node.lineno}: property(lambda ...)"
                )
            if isinstance(node, ast.Expr):
                assert not isinstance(node.value, ast.IfExp), (
                    f"{name}.py line {node.lineno}: a conditional expression used as a statement"
                )
            if isinstance(node, ast.Compare) and len(node.ops) == 1:
                same = ast.dump(node.left) == ast.dump(node.comparators[0])
                assert not (same and isinstance(node.ops[0], ast.NotEq)), (
                    f"{name}.py line {node.lineno}: x != x as a NaN test (use math.isnan)"
                )


@pytest.mark.slow
def test_one_buffered_uniform_helper_and_one_atomic_write_helper():
    for name, tree in modules().items():
        calls = {ast.unparse(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
        if name != "fileio":
            assert not {"os.replace", "tempfile.mkstemp"} & calls, f"{name}.py writes files itself"
        buffers = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and _draws_a_block(n)]
        assert name == "rng" or not buffers, f"{name}.py buffers uniforms itself"


def _draws_a_block(call: ast.Call) -> bool:
    """``<generator>.random(...).tolist()``: numbers drawn at once to be handed out one by one."""
    func = call.func
    if not (isinstance(func, ast.Attribute) and func.attr == "tolist"):
        return False
    inner = func.value
    return isinstance(inner, ast.Call) and getattr(inner.func, "attr", None) == "random"
