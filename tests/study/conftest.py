"""Finished tiny runs of ``study qlearn`` and ``study neat``, made once per test session through
the real entry point and shared (read-only) by the tests that inspect them."""

import pytest

from tests.study.budgets import NEAT_RUN_ARGS, Q_ARGS
from tests.study.study_helpers import run_cli


@pytest.fixture(scope="session")
def q_run(tmp_path_factory):
    """A finished 30-episode Q-learning run on map1_loop, seed 3."""
    out = tmp_path_factory.mktemp("q") / "run"
    assert run_cli(["qlearn", *Q_ARGS, "--seed", "3", "--out", out]) == 0
    return out


@pytest.fixture(scope="session")
def neat_run(tmp_path_factory):
    """A finished 2-generation NEAT run (population 10) on map1_loop, seed 3."""
    out = tmp_path_factory.mktemp("neat") / "run"
    argv = ["neat", *NEAT_RUN_ARGS, "--generations", "2", "--seed", "3", "--out", out]
    assert run_cli(argv) == 0
    return out
