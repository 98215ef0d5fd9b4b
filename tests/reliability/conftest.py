"""Fixtures of the reliability tests: the real ``study`` command in a child process, signalled
or killed like a user (or the machine) would; and the fixtures of the study tests they use too
(the CLI entry point, the lock-holding child, the finished tiny runs)."""

import os
import shutil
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


def spawn_study(argv: list, **kwargs) -> subprocess.Popen:
    """``python -m study.cli ARGV`` from the repository root in a child process, stdout and
    stderr captured, SIGINT restored to its default."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    return subprocess.Popen(
        [sys.executable, "-m", "study.cli", *map(str, argv)],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=_sigint_default, **kwargs,
    )  # fmt: skip


def end_child(child: subprocess.Popen) -> None:
    """Kill ``child`` if it still runs (a test that failed before it ended) and close its
    pipes."""
    if child.poll() is None:
        child.kill()
        child.wait()
    for stream in (child.stdout, child.stderr):
        if stream is not None:
            stream.close()


def wait_until(path: Path, child: subprocess.Popen, timeout: float = 120) -> None:
    """Wait until ``path`` exists (the child has got that far); an error if the child ends
    first or the time runs out."""
    end = time.monotonic() + timeout
    while not path.exists():
        if child.poll() is not None:
            raise AssertionError(f"the child ended ({child.returncode}) before {path} existed")
        if time.monotonic() > end:
            raise AssertionError(f"{path} did not appear within {timeout} s")
        time.sleep(0.01)


@pytest.fixture
def start_study():
    """``start_study(argv, **popen_kwargs)``: ``spawn_study``, with any child still running at
    teardown killed."""
    children = []

    def start(argv: list, **kwargs) -> subprocess.Popen:
        children.append(spawn_study(argv, **kwargs))
        return children[-1]

    yield start
    for child in children:
        end_child(child)


@pytest.fixture(scope="session")
def wait_for():
    """``wait_for(path, child, timeout=120)``: ``wait_until``."""
    return wait_until


def timed_straight_run(command: str, args: list, folder: Path, first_file: str) -> float:
    """Run ``study COMMAND ARGS --out FOLDER`` to its end in a child process, never stopped,
    and return how long it ran after ``first_file`` appeared in ``folder``, in seconds: the
    span that the interrupting tests draw their moments from (``tests/reliability/moments``),
    measured on this machine, as the interrupted children run."""
    child = spawn_study([command, *args, "--out", folder])
    try:
        wait_until(folder / first_file, child)
        started = time.monotonic()
        _, err = child.communicate(timeout=600)  # reading its pipes: a full one would block it
        span = time.monotonic() - started
        assert child.returncode == 0, err
    finally:
        end_child(child)
    return span


@pytest.fixture
def stop_during(start_study, wait_for):
    """``stop_during(command, args, folder, first_file, fraction, span, signum)``: start
    ``study COMMAND ARGS --out FOLDER`` in a child, wait until ``first_file`` appears there,
    send it ``signum`` ``fraction * span`` s later and return the ended child.

    A child that ended before that moment (this machine ran it faster than it ran the straight
    run, whose length ``span`` is) is started again into an emptied folder with ``span``
    halved, up to 4 times: the signal always reaches a running child, never a finished one."""

    def stop(command, args, folder, first_file, fraction, span, signum) -> subprocess.Popen:
        for _ in range(4):
            child = start_study([command, *args, "--out", folder])
            wait_for(folder / first_file, child)
            time.sleep(fraction * span)
            if child.poll() is None:
                child.send_signal(signum)
                child.wait(timeout=120)
                return child
            assert child.returncode == 0, child.stderr.read()
            shutil.rmtree(folder)
            span /= 2
        raise AssertionError(f"study {command} always ended before {fraction} of its run")

    return stop
