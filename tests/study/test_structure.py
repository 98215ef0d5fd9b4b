"""The application layer has no import cycles, lazy imports inside functions included: each
concept has one owner (presets in ``study.presets``, run folders and resume in ``study.runs``),
and modules import what they build on, never the other way round."""

import ast
import functools
import inspect
from dataclasses import fields
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@functools.cache
def parsed(path: Path) -> ast.Module:
    """The syntax tree of a source file, parsed once for all the tests here (they only read
    it): several tests walk every module of ``study``."""
    return ast.parse(path.read_text(encoding="utf-8"))


@functools.cache
def nodes(path: Path) -> tuple[ast.AST, ...]:
    """Every node of ``parsed(path)``, in the order of ``ast.walk``."""
    return tuple(ast.walk(parsed(path)))


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def study_imports(package: str = "study") -> dict[str, set[str]]:
    """Module -> the modules of ``package`` it imports anywhere in its body. ``from pkg import
    sub`` depends on the submodule ``pkg.sub`` when there is one, not on the package."""
    files = {module_name(p): p for p in (ROOT / package).rglob("*.py")}
    graph = {}
    for name, path in files.items():
        deps = set()
        for node in nodes(path):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(package):
                subs = {f"{node.module}.{a.name}" for a in node.names} & files.keys()
                deps |= subs if len(subs) == len(node.names) else subs | {node.module}
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name.startswith(package)}
        graph[name] = (deps & files.keys()) - {name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(node, path):
        state[node] = 1
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                return path[path.index(dep) :] + [dep]
            if dep not in state and (cycle := visit(dep, path + [dep])):
                return cycle
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node, [node])):
            return cycle
    return None


def test_the_checker_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


@pytest.mark.slow
def test_study_has_no_import_cycle():
    graph = study_imports()
    assert {"study.cli", "study.compare", "study.presets", "study.runs"} <= graph.keys()
    assert find_cycle(graph) is None


@pytest.mark.slow
def test_presets_are_a_leaf():
    """``study.presets`` imports nothing of ``study`` but its own TOML reader, a leaf too."""
    graph = study_imports()
    assert graph["study.presets"] == {"study.presets.config_files"}
    assert graph["study.presets.config_files"] == set()


@pytest.mark.parametrize("package", ["neatlite", "qlearn", "sim"])
@pytest.mark.slow
def test_no_library_has_an_import_cycle(package):
    """The libraries too (``sim.track_loading`` sits above ``sim.track`` and
    ``sim.trackcheck``, which needs ``Track``)."""
    graph = study_imports(package)
    assert len(graph) > 5
    assert find_cycle(graph) is None


def test_every_preset_registry_has_one_entry_per_preset_name():
    """The preset names are ``study.presets.PRESET_NAMES``: each learner's registry, the
    comparison's and the command line's ``--preset`` choices are exactly those names."""
    from study import presets
    from study.cli import build_parser

    names = set(presets.PRESET_NAMES)
    assert presets.DEFAULT_PRESET in names
    for registry in (presets.NEAT_PRESETS, presets.NEAT_GENERATIONS, presets.Q_PRESETS,
                     presets.LEARNING_SIGNALS, presets.COMPARE_PRESETS):  # fmt: skip
        assert registry.keys() == names
    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    for command in ("qlearn", "neat", "compare"):
        preset = next(a for a in commands[command]._actions if a.dest == "preset")
        assert tuple(preset.choices) == presets.PRESET_NAMES


def test_the_default_preset_is_written_only_in_study_presets():
    """``DEFAULT_PRESET`` is its one definition: no other module of ``study`` spells the
    default preset's name as a literal."""
    from study.presets import DEFAULT_PRESET

    spelled = [
        f"{path.relative_to(ROOT)}:{node.lineno}"
        for path in (ROOT / "study").rglob("*.py")
        if (ROOT / "study" / "presets") not in path.parents
        for node in nodes(path)
        if isinstance(node, ast.Constant) and node.value == DEFAULT_PRESET
    ]
    assert spelled == []


def top_level_names(path: Path) -> tuple[set[str], set[str]]:
    """(names a module defines or declares public in ``__all__``, names it only imports) at
    its top level, ``if``/``try`` blocks included."""
    defined, imported = set(), set()
    body = list(parsed(path).body)
    while body:
        node = body.pop()
        if isinstance(node, ast.If | ast.Try):
            body += node.body + node.orelse + getattr(node, "finalbody", [])
            body += [s for h in getattr(node, "handlers", []) for s in h.body]
        elif isinstance(node, ast.Import | ast.ImportFrom):
            imported |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            defined.add(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names = {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}
            defined |= names
            if "__all__" in names and isinstance(node.value, ast.List | ast.Tuple):
                defined |= {e.value for e in node.value.elts if isinstance(e, ast.Constant)}
    return defined, imported - defined


@pytest.mark.slow
def test_every_study_name_is_imported_from_its_home_module():
    """A name of the application layer has one home: code imports it from the module that
    defines it, never through another module that imports it too (a "public here too"
    re-export). A package's ``__all__`` (``study.fastq``) is its declared interface."""
    files = {module_name(p): p for p in (ROOT / "study").rglob("*.py")}
    only_imported = {name: top_level_names(path)[1] for name, path in files.items()}
    importers = [p for folder in ("study", "tests", "benchmarks", "examples")
                 for p in (ROOT / folder).rglob("*.py")]  # fmt: skip
    through = [
        f"{path.relative_to(ROOT)}:{node.lineno}: {alias.name} from {node.module}"
        for path in importers
        for node in nodes(path)
        if isinstance(node, ast.ImportFrom) and node.module in files
        for alias in node.names
        if alias.name in only_imported[node.module] and f"{node.module}.{alias.name}" not in files
    ]
    assert through == []


def literal_defaults(names: set[str]) -> list[str]:
    """Where a parameter or dataclass field of ``study`` called one of ``names`` gets a
    non-zero number as its default (0 means "none", not a restated default)."""
    found = []
    for path in (ROOT / "study").rglob("*.py"):
        for node in nodes(path):
            pairs = []
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                args = node.args
                positional = args.posonlyargs + args.args
                pairs += zip(positional[len(positional) - len(args.defaults) :], args.defaults)
                pairs += [(a, d) for a, d in zip(args.kwonlyargs, args.kw_defaults) if d]
                pairs = [(a.arg, d) for a, d in pairs]
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                pairs = [(node.target.id, node.value)] if node.value is not None else []
            found += [
                f"{path.relative_to(ROOT)}:{default.lineno}: {name} = {default.value}"
                for name, default in pairs
                if name in names and isinstance(default, ast.Constant) and default.value
            ]
    return found


def test_the_save_interval_and_the_test_jitter_are_named_once():
    """``study.q_run.SAVE_EVERY`` and ``study.evaluate.TEST_JITTER`` are the defaults of
    every ``save_every`` and test ``jitter`` in ``study``: none restates the number."""
    from study.evaluate import TEST_JITTER
    from study.fastq.runs import train_q_batch
    from study.q_run import SAVE_EVERY, run_qlearning

    assert literal_defaults({"save_every", "jitter", "test_jitter"}) == []
    for run in (run_qlearning, train_q_batch):
        defaults = {k: p.default for k, p in inspect.signature(run).parameters.items()}
        assert (defaults["save_every"], defaults["test_jitter"]) == (SAVE_EVERY, TEST_JITTER)


def test_the_validation_poses_and_the_neat_test_drives_are_named_once():
    """``study.presets.VALIDATION_EPISODES`` is the default of every ``validation_episodes``
    in ``study``, and ``study.presets.NEAT_TEST_EPISODES`` the one of ``study neat
    --test-episodes``: none restates the number."""
    from dataclasses import fields

    from study.anytime import CurvePlan
    from study.cli import build_parser
    from study.neat_run import run_neat
    from study.presets import NEAT_TEST_EPISODES, VALIDATION_EPISODES, ComparePreset

    assert literal_defaults({"validation_episodes"}) == []
    for plan in (CurvePlan, ComparePreset):
        field = next(f for f in fields(plan) if f.name == "validation_episodes")
        assert field.default == VALIDATION_EPISODES
    defaults = {k: p.default for k, p in inspect.signature(run_neat).parameters.items()}
    assert defaults["validation_episodes"] == VALIDATION_EPISODES
    commands = next(a for a in build_parser()._actions if a.dest == "command").choices
    option = next(a for a in commands["neat"]._actions if a.dest == "test_episodes")
    assert option.default is None and f"({NEAT_TEST_EPISODES};" in option.help
    cli = (ROOT / "study" / "cli.py").read_text(encoding="utf-8")
    assert "NEAT_TEST_EPISODES if args.test_episodes is None" in cli


@pytest.mark.parametrize("package", ["study", "neatlite", "qlearn", "sim"])
def test_no_module_re_exports_an_imported_name_through_all(package):
    """A module's ``__all__`` lists what it defines: a name it imports (``study.measures``'
    ``summarize`` in ``study.evaluate``, ``qlearn.history``'s ``EpisodeRecord`` in
    ``qlearn.loop``, say) has its home elsewhere. A package's ``__all__`` (``study.fastq``,
    ``qlearn``) is its declared interface, and may gather its submodules' names."""
    listed = []
    for path in (ROOT / package).rglob("*.py"):
        if path.name == "__init__.py":
            continue
        body = parsed(path).body
        imported = {(a.asname or a.name).split(".")[0]
                    for node in body if isinstance(node, ast.Import | ast.ImportFrom)
                    for a in node.names}  # fmt: skip
        exported = {e.value
                    for node in body if isinstance(node, ast.Assign)
                    and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets)
                    for e in ast.walk(node.value) if isinstance(e, ast.Constant)}  # fmt: skip
        listed += [f"{path.relative_to(ROOT)}: {name}" for name in sorted(exported & imported)]
    assert listed == []


def test_the_laps_and_the_budget_point_episodes_are_named_once():
    """``study.presets.DEFAULT_LAPS`` and ``CURVE_EPISODES`` are the defaults of every
    ``laps`` and ``curve_episodes`` in ``study`` and of ``CurvePlan.episodes``: none restates
    the number."""
    from study.anytime import CurvePlan
    from study.presets import CURVE_EPISODES, DEFAULT_LAPS, ComparePreset

    assert literal_defaults({"laps", "curve_episodes"}) == []
    defaults = {f.name: f.default for f in fields(CurvePlan)}
    assert (defaults["episodes"], defaults["laps"]) == (CURVE_EPISODES, DEFAULT_LAPS)
    preset = {f.name: f.default for f in fields(ComparePreset)}
    assert (preset["curve_episodes"], preset["laps"]) == (CURVE_EPISODES, DEFAULT_LAPS)
