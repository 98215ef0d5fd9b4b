"""Fixtures of the reliability tests: the real ``study`` command in a child process, signalled
or killed like a user (or the machine) would; and the fixtures of the study tests they use too
(the CLI entry point, the lock-holding child, the finished tiny runs)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.study.conftest import hold_lock, neat_run, q_run, run_cli  # noqa: F401

ROOT = Path(__file__).resolve().parents[2]


def _sigint_default() -> None:
    # a child of a non-interactive shell may start with SIGINT ignored; Python then installs
    # no KeyboardInterrupt handler (docs: FACTS, "SIGINT and background jobs")
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def start_study():
    """``start_study(argv, **popen_kwargs)``: ``python -m study.cli ARGV`` from the repository
    root in a child process, stdout and stderr captured, SIGINT restored to its default. Any
    child still running at teardown (a test that failed before it ended) is killed."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    children = []

    def start(argv: list, **kwargs) -> subprocess.Popen:
        child = subprocess.Popen(
            [sys.executable, "-m", "study.cli", *map(str, argv)],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            preexec_fn=_sigint_default, **kwargs,
        )  # fmt: skip
        children.append(child)
        return child

    yield start
    for child in children:
        if child.poll() is None:
            child.kill()
            child.wait()
        for stream in (child.stdout, child.stderr):
            if stream is not None:
                stream.close()


@pytest.fixture(scope="session")
def wait_for():
    """``wait_for(path, child, timeout=120)``: wait until ``path`` exists (the child has got
    that far); an error if the child ends first or the time runs out."""

    def wait(path: Path, child: subprocess.Popen, timeout: float = 120) -> None:
        end = time.monotonic() + timeout
        while not path.exists():
            if child.poll() is not None:
                raise AssertionError(f"the child ended ({child.returncode}) before {path} existed")
            if time.monotonic() > end:
                raise AssertionError(f"{path} did not appear within {timeout} s")
            time.sleep(0.01)

    return wait
