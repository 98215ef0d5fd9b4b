"""Fixtures of the reliability tests: the real ``study`` command in a child process, signalled
or killed like a user (or the machine) would; and the fixtures of the study tests they use too
(the CLI entry point, the lock-holding child, the finished tiny runs).

The children are forked by a warm launcher (``tests/reliability/launcher.py``), one per pytest
worker, instead of each starting an interpreter: side by side, ``python -m pytest
tests/reliability -n 2 --dist loadfile`` took 16.3-16.9 s wall, 22.5-23.0 s user CPU against
27.6-29.6 s and 39.1-40.3 s with a fresh ``python -m study.cli`` per child (2 rounds each).
``tests/study/test_play_maps.py`` still starts ``python -m study.cli`` itself."""

import json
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


class LaunchedStudy:
    """A ``study`` child forked by the launcher, with the parts of ``subprocess.Popen``'s
    interface the tests use: ``pid``, ``poll``, ``wait``, ``send_signal``, ``kill``,
    ``returncode``, and ``stdout`` / ``stderr`` (its output files, to read)."""

    def __init__(self, launcher: "Launcher", pid: int, out: Path, err: Path):
        self.launcher, self.pid, self.returncode = launcher, pid, None
        self.stdout = open(out, encoding="utf-8")  # noqa: SIM115 (closed by end_child)
        self.stderr = open(err, encoding="utf-8")  # noqa: SIM115

    def poll(self) -> int | None:
        if self.returncode is None:
            self.returncode = self.launcher.ask({"poll": self.pid})["code"]
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            limit = 3600.0 if timeout is None else timeout
            self.returncode = self.launcher.ask({"wait": self.pid, "timeout": limit})["code"]
            if self.returncode is None:
                raise subprocess.TimeoutExpired(f"study child {self.pid}", limit)
        return self.returncode

    def send_signal(self, signum: int) -> None:
        if self.poll() is None:
            os.kill(self.pid, signum)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)


class Launcher:
    """The warm launcher process (``tests/reliability/launcher.py``) and its requests: one per
    pytest worker, started when a test first needs a ``study`` child."""

    def __init__(self, logs: Path):
        env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
        self.logs, self.count = logs, 0
        self.process = subprocess.Popen(
            [sys.executable, "-m", "tests.reliability.launcher"], cwd=ROOT, env=env,
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        ready = self.process.stdout.readline()
        assert ready.startswith('{"ready"'), f"the launcher did not start: {ready!r}"

    def ask(self, request: dict) -> dict:
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()
        answer = self.process.stdout.readline()
        assert answer, f"the launcher ended ({self.process.poll()}) instead of answering {request}"
        return json.loads(answer)

    def start(self, argv: list) -> LaunchedStudy:
        """``python -m study.cli ARGV`` from the repository root, as a forked child."""
        self.count += 1
        out, err = (self.logs / f"{self.count}.{name}" for name in ("out", "err"))
        pid = self.ask({"run": [str(a) for a in argv], "stdout": str(out), "stderr": str(err)})
        return LaunchedStudy(self, pid["pid"], out, err)

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait(timeout=60)
        self.process.stdout.close()


@pytest.fixture(scope="session")
def launcher(tmp_path_factory):
    """The session's ``Launcher`` of ``study`` children."""
    started = Launcher(tmp_path_factory.mktemp("launched"))
    yield started
    started.close()


def end_child(child: LaunchedStudy) -> None:
    """Kill ``child`` if it still runs (a test that failed before it ended) and close its
    output files."""
    if child.poll() is None:
        child.kill()
        child.wait()
    child.stdout.close()
    child.stderr.close()


def wait_until(path: Path, child: LaunchedStudy, timeout: float = 120) -> None:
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
def start_study(launcher):
    """``start_study(argv)``: ``python -m study.cli ARGV`` from the repository root in a child
    process (forked by the warm ``launcher``), stdout and stderr kept in files, SIGINT raising
    KeyboardInterrupt; any child still running at teardown is killed."""
    children = []

    def start(argv: list) -> LaunchedStudy:
        children.append(launcher.start(argv))
        return children[-1]

    yield start
    for child in children:
        end_child(child)


def timed_straight_run(
    launcher: Launcher, command: str, args: list, folder: Path, first_file: str
) -> float:
    """Run ``study COMMAND ARGS --out FOLDER`` to its end in a child process, never stopped,
    and return how long it ran after ``first_file`` appeared in ``folder``, in seconds: the
    span that the interrupting tests draw their moments from (``tests/reliability/moments``),
    measured on this machine, as the interrupted children run."""
    child = launcher.start([command, *args, "--out", folder])
    try:
        wait_until(folder / first_file, child)
        started = time.monotonic()
        code = child.wait(timeout=600)
        span = time.monotonic() - started
        assert code == 0, child.stderr.read()
    finally:
        end_child(child)
    return span


@pytest.fixture
def stop_during(start_study):
    """``stop_during(command, args, folder, first_file, fraction, span, signum)``: start
    ``study COMMAND ARGS --out FOLDER`` in a child, wait until ``first_file`` appears there,
    send it ``signum`` ``fraction * span`` s later and return the ended child.

    A child that ended before the signal reached it (this machine ran it faster than it ran
    the straight run, whose length ``span`` is; or, at a late moment, it ended just then) is
    started again into an emptied folder with ``span`` halved, up to 4 times: the signal
    always reaches a running child, never a finished one."""

    def stop(command, args, folder, first_file, fraction, span, signum) -> LaunchedStudy:
        for _ in range(4):
            child = start_study([command, *args, "--out", folder])
            wait_until(folder / first_file, child)
            time.sleep(fraction * span)
            child.send_signal(signum)  # only if it still runs
            if child.wait(timeout=120) != 0:
                return child
            assert child.returncode == 0, child.stderr.read()
            shutil.rmtree(folder)
            span /= 2
        raise AssertionError(f"study {command} always ended before {fraction} of its run")

    return stop
