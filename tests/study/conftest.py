"""Fixtures of the tests of ``study/``: the CLI entry point with an exit code, small readers of
the files a run writes, a child process that holds a run folder's lock, and finished tiny runs
of ``study qlearn`` and ``study neat``, made once per test session through the real entry point
and shared (read-only) by the tests that inspect them.

The helpers are factories: the fixture is the function, and a test calls it with its own
arguments. ``run_cli``, the readers and ``folder_state`` keep no state, so they are built once
per session, which also lets module- and session-scoped fixtures (and Hypothesis tests) take
them; ``hold_lock`` is built per test, to kill its holders at the test's end. The budgets the
runs use are constants of ``tests/study/budgets.py``: tests need them while pytest collects.
"""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from study.cli import main
from tests.study.budgets import NEAT_RUN_ARGS, Q_RUN_ARGS

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def run_cli():
    """``run_cli(argv)``: ``study.cli.main(argv)`` as an exit code (argparse's own exits
    included); the items of ``argv`` may be any objects, paths and numbers included."""

    def run(argv: list) -> int:
        try:
            return main([str(a) for a in argv])
        except SystemExit as exc:  # argparse rejects bad arguments by exiting
            return int(exc.code)

    return run


@pytest.fixture(scope="session")
def read_csv():
    """``read_csv(path)``: the rows of a CSV file, as dicts of strings."""

    def read(path) -> list[dict[str, str]]:
        with open(path, newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))

    return read


@pytest.fixture(scope="session")
def read_json():
    """``read_json(path)``: the contents of a JSON file."""

    def read(path):
        return json.loads(path.read_text(encoding="utf-8"))

    return read


@pytest.fixture(scope="session")
def folder_state():
    """``folder_state(folder)``: every file under ``folder`` with its (size, mtime_ns), a
    fingerprint of its contents."""

    def state(folder) -> dict[str, tuple[int, int]]:
        return {
            str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*"))
            if p.is_file()
        }

    return state


@pytest.fixture
def hold_lock():
    """``hold_lock(folder)``: a child process that takes ``folder``'s run lock and sleeps until
    killed. The test may kill it itself (to see the lock released); any holder still alive is
    killed at teardown."""
    code = (
        "import sys, time; from study import runlock; runlock.acquire(sys.argv[1]); "
        "print('locked', flush=True); time.sleep(600)"
    )
    holders = []

    def hold(folder: Path) -> subprocess.Popen:
        child = subprocess.Popen(
            [sys.executable, "-c", code, str(folder)], cwd=ROOT, stdout=subprocess.PIPE, text=True
        )
        holders.append(child)
        assert child.stdout.readline().strip() == "locked"
        return child

    yield hold
    for child in holders:
        child.kill()  # nothing if the test killed it already
        child.wait()
        child.stdout.close()


@pytest.fixture(scope="session")
def q_run(tmp_path_factory, run_cli):
    """A finished 30-episode Q-learning run on map1_loop, seed 3."""
    out = tmp_path_factory.mktemp("q") / "run"
    assert run_cli(["qlearn", *Q_RUN_ARGS, "--seed", "3", "--out", out]) == 0
    return out


@pytest.fixture(scope="session")
def neat_run(tmp_path_factory, run_cli):
    """A finished 2-generation NEAT run (population 10) on map1_loop, seed 3."""
    out = tmp_path_factory.mktemp("neat") / "run"
    argv = ["neat", *NEAT_RUN_ARGS, "--generations", "2", "--seed", "3", "--out", out]
    assert run_cli(argv) == 0
    return out
