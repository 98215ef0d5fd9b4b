"""Helpers of the reliability tests: the real ``study`` command in a child process, signalled
or killed like a user (or the machine) would."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _sigint_default() -> None:
    # a child of a non-interactive shell may start with SIGINT ignored; Python then installs
    # no KeyboardInterrupt handler (docs: FACTS, "SIGINT and background jobs")
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_study(argv: list, **kwargs) -> subprocess.Popen:
    """``python -m study.cli ARGV`` from the repository root, stdout and stderr captured."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    return subprocess.Popen(
        [sys.executable, "-m", "study.cli", *map(str, argv)],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=_sigint_default, **kwargs,
    )  # fmt: skip


def run_study(argv: list, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``study ARGV`` in a child process to the end."""
    child = start_study(argv)
    out, err = child.communicate(timeout=timeout)
    return subprocess.CompletedProcess(child.args, child.returncode, out, err)


def wait_for(path: Path, child: subprocess.Popen, timeout: float = 120) -> None:
    """Wait until ``path`` exists (the child has got that far)."""
    end = time.monotonic() + timeout
    while not path.exists():
        if child.poll() is not None:
            raise AssertionError(f"the child ended ({child.returncode}) before {path} existed")
        if time.monotonic() > end:
            raise AssertionError(f"{path} did not appear within {timeout} s")
        time.sleep(0.01)


def hold_lock(folder: Path) -> subprocess.Popen:
    """A child process that takes ``folder``'s run lock and sleeps until killed."""
    code = (
        "import sys, time; from study import runlock; runlock.acquire(sys.argv[1]); "
        "print('locked', flush=True); time.sleep(600)"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code, str(folder)], cwd=ROOT, stdout=subprocess.PIPE, text=True
    )
    assert child.stdout.readline().strip() == "locked"
    return child
