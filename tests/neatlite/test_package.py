"""The package surface: exported names, no heavy imports, no neat-python in library code."""

import ast
import pathlib
import subprocess
import sys

import pytest

import neatlite

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_exported_names_exist():
    for name in neatlite.__all__:
        assert getattr(neatlite, name) is not None, name
    for name in ["Config", "Population", "Genome", "FeedForwardNetwork", "BatchNetwork",
                 "StdOutReporter", "StatisticsReporter", "Checkpointer", "restore_checkpoint",
                 "ParallelEvaluator", "ConfigError", "CheckpointError", "GenomeFileError",
                 "FitnessError"]:  # fmt: skip
        assert name in neatlite.__all__
        if name.endswith("Error"):
            assert issubclass(getattr(neatlite, name), ValueError), name


@pytest.mark.slow
def test_import_needs_no_matplotlib_and_visualize_loads_on_demand():
    code = ("import sys, neatlite; assert 'matplotlib' not in sys.modules; "
            "assert callable(neatlite.visualize.draw_net)")  # fmt: skip
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_library_never_imports_neat_python_or_global_random():
    for path in (ROOT / "neatlite").rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            for name in names:
                assert name.split(".")[0] not in {"neat", "random"}, (path, name)
        assert "np.random.seed" not in path.read_text(), path
