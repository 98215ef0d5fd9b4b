"""``docs/paper-map.md`` stays true: every code and test reference in it names something real.

The map cites code as ``path::symbol`` in backticks, e.g. ``neatlite/distance.py::paper_distance``
or ``tests/neatlite/test_distance.py::test_paper_eq1_by_hand``, and plain files as ``path``
(``study/presets/neat_paper.ini``). This test parses the map and, without importing any project
module (``ast`` and ``configparser`` only), checks that

* every referenced file exists;
* every Python symbol is defined in its file: a top-level function, class or assigned name, or
  ``Class.member`` (a method, property, dataclass field or class attribute), nested as deep as
  the dots go;
* every symbol in a ``tests/**/test_*.py`` file is a test function (``test_...``);
* every INI reference ``file.ini::Section.key`` names a key present in that section;
* every row of a table with "Code" and "Test" columns has a reference or "—" in both.

So renaming a function, a test or a config key without updating the map fails here.
"""

from __future__ import annotations

import ast
import configparser
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "docs" / "paper-map.md"

# `path` or `path::symbol`: a path with no spaces and a file extension of the project's files
# (so that a dotted name such as `numpy.random.Generator` is not taken for a file).
EXTENSIONS = "py|ini|md|json|png|gif|csv|npz|toml|txt|cfg|yaml|yml"
REFERENCE = re.compile(rf"`([A-Za-z0-9_./-]+\.(?:{EXTENSIONS}))(?:::([A-Za-z0-9_.]+))?`")
NO_ENTRY = "—"


def references(text: str) -> list[tuple[str, str | None]]:
    """All ``(path, symbol or None)`` references in Markdown text, in order of appearance."""
    return [(path, symbol or None) for path, symbol in REFERENCE.findall(text)]


def _members(body: list[ast.stmt]) -> dict[str, ast.AST]:
    """Names defined directly in a module or class body, with their defining nodes."""
    found: dict[str, ast.AST] = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            found[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            found[node.target.id] = node
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                for name in ast.walk(target):
                    if isinstance(name, ast.Name):
                        found[name.id] = node
    return found


def python_symbol_problem(path: Path, symbol: str) -> str | None:
    """Why ``symbol`` is not defined in the Python file ``path`` (None when it is)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    body: list[ast.stmt] = tree.body
    parts = symbol.split(".")
    for depth, part in enumerate(parts):
        node = _members(body).get(part)
        if node is None:
            where = ".".join(parts[:depth]) or "module level"
            return f"{part!r} is not defined at {where}"
        if depth < len(parts) - 1:
            if not isinstance(node, ast.ClassDef):
                return f"{'.'.join(parts[: depth + 1])!r} is not a class"
            body = node.body
    return None


def ini_key_problem(path: Path, symbol: str) -> str | None:
    """Why ``Section.key`` is not in the INI file ``path`` (None when it is)."""
    section, _, key = symbol.partition(".")
    parser = configparser.ConfigParser(interpolation=None)
    parser.read(path, encoding="utf-8")
    if not parser.has_section(section):
        return f"no section [{section}]"
    if key and not parser.has_option(section, key):
        return f"no key {key!r} in [{section}]"
    return None


def is_test_file(path: str) -> bool:
    return path.startswith("tests/") and Path(path).name.startswith("test_")


def reference_problem(root: Path, path: str, symbol: str | None) -> str | None:
    """Why a reference of the map is wrong (None when it is right)."""
    file = root / path
    if not file.is_file():
        return "file does not exist"
    if symbol is None:
        return None
    if file.suffix == ".py":
        if is_test_file(path) and not symbol.split(".")[-1].startswith("test"):
            return "a reference into a test file must name a test function"
        return python_symbol_problem(file, symbol)
    if file.suffix == ".ini":
        return ini_key_problem(file, symbol)
    return f"cannot check a symbol inside a {file.suffix} file"


def table_rows(text: str) -> list[tuple[int, dict[str, str]]]:
    """Rows of every Markdown table with a "Code..." and a "Test..." column, by header word."""
    rows: list[tuple[int, dict[str, str]]] = []
    header: list[str] | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells
        elif set("".join(cells)) <= set("-: "):
            continue
        else:
            named = {h.split(" ")[0]: c for h, c in zip(header, cells, strict=False) if h}
            if "Code" in named and "Test" in named:
                rows.append((number, named))
    return rows


def _map_text() -> str:
    assert MAP.is_file(), f"{MAP} is missing"
    return MAP.read_text(encoding="utf-8")


def test_the_map_cites_code_and_tests_in_quantity():
    refs = references(_map_text())
    code = {(p, s) for p, s in refs if s and not p.startswith("tests/")}
    tests = {(p, s) for p, s in refs if s and is_test_file(p)}
    assert len(code) >= 250 and len(tests) >= 150, (len(code), len(tests))


@pytest.mark.slow
def test_every_reference_names_an_existing_file_and_symbol():
    problems = [
        f"`{path}{'::' + symbol if symbol else ''}`: {problem}"
        for path, symbol in sorted(set(references(_map_text())), key=str)
        if (problem := reference_problem(ROOT, path, symbol)) is not None
    ]
    assert not problems, "docs/paper-map.md has stale references:\n" + "\n".join(problems)


def test_every_table_row_has_code_and_test_entries():
    rows = table_rows(_map_text())
    assert len(rows) >= 150
    bad = []
    for number, row in rows:
        for column in ("Code", "Test"):
            cell = row.get(column, "")
            if not references(cell) and NO_ENTRY not in cell:
                bad.append(f"line {number}: the {column} column has no reference and no {NO_ENTRY}")
    assert not bad, "\n".join(bad)


def test_the_checker_catches_renamed_names(tmp_path):
    """The resolver itself, on a small module: what exists passes, a renamed name fails."""
    (tmp_path / "tests").mkdir()
    (tmp_path / "mod.py").write_text(
        "from dataclasses import dataclass\n"
        "LIMIT = 3\n"
        "def f():\n    pass\n"
        "@dataclass\nclass C:\n    field: int = 1\n    other = 2\n"
        "    def method(self):\n        pass\n"
        "    class Inner:\n        def g(self):\n            pass\n",
        encoding="utf-8",
    )
    (tmp_path / "tests" / "test_mod.py").write_text("def test_it():\n    pass\n", encoding="utf-8")
    (tmp_path / "c.ini").write_text("[NEAT]\npop_size = 200\n", encoding="utf-8")
    good = ["LIMIT", "f", "C", "C.field", "C.other", "C.method", "C.Inner.g"]
    for symbol in good:
        assert reference_problem(tmp_path, "mod.py", symbol) is None, symbol
    for symbol in ("g", "F", "C.fields", "C.Inner.h", "f.x", "LIMIT.y"):
        assert reference_problem(tmp_path, "mod.py", symbol) is not None, symbol
    assert reference_problem(tmp_path, "tests/test_mod.py", "test_it") is None
    assert reference_problem(tmp_path, "tests/test_mod.py", "test_gone") is not None
    assert reference_problem(tmp_path, "c.ini", "NEAT.pop_size") is None
    assert reference_problem(tmp_path, "c.ini", "NEAT.popsize") is not None
    assert reference_problem(tmp_path, "c.ini", "DefaultGenome") is not None
    assert reference_problem(tmp_path, "missing.py", None) == "file does not exist"
    assert reference_problem(tmp_path, "c.ini", None) is None


def test_references_and_table_rows_are_parsed_as_written():
    text = (
        "See `a/b.py::C.m`, `x.ini` and `tests/t/test_a.py::test_x`; not `plain words`,\n"
        "not `numpy.random.Generator` and not `a.py::`.\n"
        "\n| Mechanism | Code (what) | Test |\n|---|---|---|\n| m | `a.py::f` | — |\n\nafter\n"
        "\n| Other | Table |\n|---|---|\n| `b.py::g` | x |\n"
    )
    assert references(text) == [
        ("a/b.py", "C.m"), ("x.ini", None), ("tests/t/test_a.py", "test_x"), ("a.py", "f"),
        ("b.py", "g"),
    ]  # fmt: skip
    rows = table_rows(text)
    assert [(n, r["Code"], r["Test"]) for n, r in rows] == [(6, "`a.py::f`", "—")]
