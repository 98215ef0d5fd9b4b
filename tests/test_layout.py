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
def test_no_module_imports_a_private_name_of_another(package):
    for path in (ROOT / package).rglob("*.py"):
        bad = private_imports(path)
        assert not bad, f"{path.relative_to(ROOT)} imports private names: {bad}"
