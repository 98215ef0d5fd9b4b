"""The package layering: neatlite/ and qlearn/ are pure algorithms, sim/ knows no learner."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {
    "neatlite": {"sim", "qlearn", "study", "neat", "gymnasium"},
    "qlearn": {"sim", "neatlite", "study", "neat", "gymnasium"},
    "sim": {"neatlite", "qlearn", "study", "neat"},
}


def imported_roots(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    roots = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            roots.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            roots.add(node.module.split(".")[0])
    return roots


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
@pytest.mark.slow
def test_package_imports_respect_layering(package):
    files = list((ROOT / package).rglob("*.py"))
    assert files, f"{package}/ has no modules"
    for path in files:
        bad = imported_roots(path) & FORBIDDEN[package]
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def private_imports(path: Path) -> list[str]:
    """``from other.module import _name`` in ``path``: a private name of another module of
    the project (a module's own package ``__init__`` re-exporting is not one)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    module = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] not in PACKAGES or node.module == module:
                continue
            found += [f"{node.module}.{a.name}" for a in node.names
                      if a.name.startswith("_") and not a.name.startswith("__")]  # fmt: skip
    return found


PACKAGES = ("neatlite", "qlearn", "sim", "study")


@pytest.mark.parametrize("package", PACKAGES)
@pytest.mark.slow
def test_no_module_imports_a_private_name_of_another(package):
    for path in (ROOT / package).rglob("*.py"):
        bad = private_imports(path)
        assert not bad, f"{path.relative_to(ROOT)} imports private names: {bad}"


NAMEDTUPLE_API = {"_replace", "_asdict", "_fields", "_make"}
"""Public methods of named tuples, despite their underscore."""


def private_attribute_reads(path: Path) -> list[str]:
    """``obj._name`` reads of another object's private attribute: any ``x._name`` but
    ``self._name`` and ``cls._name``, and but the class's own attributes read on another
    instance inside that class (``tracker._splits`` in a classmethod that builds a tracker)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    own: dict[ast.AST, set[str]] = {}
    for cls in (n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)):
        names = {n.attr for n in ast.walk(cls) if isinstance(n, ast.Attribute)
                 and isinstance(n.value, ast.Name) and n.value.id in ("self", "cls")}  # fmt: skip
        for node in ast.walk(cls):
            own[node] = own.get(node, set()) | names
    bad = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute) or not node.attr.startswith("_"):
            continue
        if node.attr.startswith("__") or node.attr in NAMEDTUPLE_API:
            continue
        if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
            continue
        if node.attr in own.get(node, set()):
            continue
        bad.append(f"line {node.lineno}: {ast.unparse(node)}")
    return bad


@pytest.mark.parametrize("package", PACKAGES)
@pytest.mark.slow
def test_no_module_reads_a_private_attribute_of_another_object(package):
    for path in (ROOT / package).rglob("*.py"):
        bad = private_attribute_reads(path)
        assert not bad, f"{path.relative_to(ROOT)} reads private attributes: {bad}"


@pytest.mark.parametrize("package", ["neatlite", "qlearn", "sim"])
def test_library_code_keeps_ruff_s_layout(package):
    """No ``# fmt: skip`` in the three libraries: their code reads in ruff's plain layout."""
    for path in (ROOT / package).rglob("*.py"):
        lines = path.read_text(encoding="utf-8").splitlines()
        skips = [i for i, line in enumerate(lines, start=1) if "fmt: skip" in line]
        assert not skips, f"{path.relative_to(ROOT)} lines {skips}: # fmt: skip"
