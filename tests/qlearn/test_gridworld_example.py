"""The gridworld example runs as a script (its real entry point) and finds the optimal walk."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from qlearn import QLearner

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_gridworld_example_learns_the_optimal_walk(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "gridworld.py"), "--episodes", "300",
         "--out", str(tmp_path / "run")],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "greedy return: -13 (optimal: -13)" in out
    assert "max |Q - Q*| over reachable states: 0.00e+00" in out
    assert out.splitlines()[3] == "^ C C C C C C C C C C G"
    files = sorted(p.name for p in (tmp_path / "run").iterdir())
    assert files == ["agent.npz", "train.csv", "train.json", "train.png"]
    agent = QLearner.load(tmp_path / "run" / "agent.npz")
    assert agent.episodes_trained == 300 and agent.action_names == ["up", "right", "down", "left"]
    assert np.isfinite(agent.q).all()


@pytest.mark.slow
def test_gridworld_many_seeds_at_once_match_the_single_seed_runs(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}

    def run(*args):
        # 100 episodes, the fewest whose "last 100 training episodes" line is a full window: the
        # batch and the single run must agree whatever the length of training
        script = str(ROOT / "examples" / "gridworld.py")
        done = subprocess.run([sys.executable, script, "--episodes", "100", *args], cwd=tmp_path,
                              env=env, capture_output=True, text=True, timeout=120)  # fmt: skip
        assert done.returncode == 0, done.stderr
        return done.stdout.splitlines()

    lines = run("--seeds", "3", "--seed", "4")
    assert [line.split(":")[0] for line in lines] == ["seed 4", "seed 5", "seed 6"]
    single = run("--seed", "5")
    mean = single[4].split(": ")[1]  # "mean reward of the last 100 training episodes: ..."
    error = single[-1].split(": ")[1]  # "max |Q - Q*| over reachable states: ..."
    assert (
        lines[1]
        == f"seed 5: mean reward of the last 100 training episodes {mean}, max |Q - Q*| {error}"
    )
