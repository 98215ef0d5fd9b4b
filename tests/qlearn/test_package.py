"""Package boundaries: qlearn imports numpy (and matplotlib only in plots.py), nothing else of ours;
and the loops work with a real Gymnasium environment."""

import ast
from pathlib import Path

import numpy as np
import pytest

import qlearn
from qlearn import QLearner, evaluate, train

PACKAGE = Path(qlearn.__file__).parent
STDLIB_OK = {
    "__future__", "bisect", "collections", "csv", "dataclasses", "io", "json", "math",
    "numbers", "operator", "os", "pathlib", "sys", "tempfile", "typing", "warnings", "zipfile",
    "zlib",
}  # fmt: skip


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.slow
def test_qlearn_imports_only_numpy_stdlib_and_itself():
    for path in PACKAGE.glob("*.py"):
        allowed = (
            STDLIB_OK | {"numpy", "qlearn"} | ({"matplotlib"} if path.name == "plots.py" else set())
        )
        extra = imported_modules(path) - allowed
        assert not extra, f"{path.name} imports {sorted(extra)}"


def test_public_names_of_the_contract_exist():
    for name in ("Discretizer", "QLearner", "ExponentialDecay", "LinearDecay", "Constant",
                 "QConfig", "train", "evaluate", "History"):  # fmt: skip
        assert hasattr(qlearn, name), name


@pytest.mark.slow
def test_train_and_evaluate_on_gymnasiums_cliff_walking():
    gym = pytest.importorskip("gymnasium")
    env = gym.make("CliffWalking-v1")
    agent = QLearner(48, 4, alpha=1.0, gamma=0.95, epsilon=1.0, seed=0)
    history = train(env, agent, 300, max_steps=200, seed=0)
    assert len(history) == 300
    walk = evaluate(env, agent, 1, max_steps=100)
    assert walk.returns == [-13.0] and walk.terminated == [True]
    assert isinstance(agent.q, np.ndarray)
