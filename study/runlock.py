"""The lock of a run folder: one process at a time trains into a folder.

A command that writes into a run folder (a new one, or one it continues with ``--resume``) first
takes ``run.lock`` in it: an operating-system lock on that file (``fcntl.flock``, or
``msvcrt.locking`` on Windows), which the kernel releases when the process ends, however it ends
(``kill -9`` included), so a killed run never leaves a stale lock behind. A second process that
asks for the same folder is refused at once, with a ``RunFolderError`` naming the lock file and
the process holding it. The file holds the holder's process id and is removed when the lock is
released normally.

Locks are held per process until ``release_all`` (``study.cli.main`` calls it when the command
ends), so several calls for one folder in one process (``apply_resume``, then the run) share
one lock.
"""

from __future__ import annotations

import os
from pathlib import Path

LOCK_NAME = "run.lock"

_HELD: dict[Path, int] = {}  # folder (resolved) -> file descriptor of its locked run.lock


class RunLockedError(ValueError):
    """Another process holds the run folder's lock (``study.runs.RunFolderError`` wraps it)."""


def _try_lock(fd: int) -> bool:
    """Take an exclusive, non-blocking lock on ``fd``; False if another process holds it."""
    try:
        import fcntl
    except ImportError:  # Windows
        import msvcrt

        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def _holder(path: Path) -> str:
    try:
        pid = path.read_text(encoding="utf-8").strip()
    except OSError:
        pid = ""
    return f"process {pid}" if pid.isdigit() else "another process"


def acquire(folder: str | Path) -> Path:
    """Lock ``folder`` (which must exist) for this process; returns the lock file's path.

    Raises:
        RunLockedError: another process holds ``folder/run.lock``.
    """
    folder = Path(folder).resolve()
    path = folder / LOCK_NAME
    if folder in _HELD:
        return path
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        if not _try_lock(fd):
            os.close(fd)
            raise RunLockedError(
                f"{path}: the run folder is in use by {_holder(path)} (a run of it is still "
                "going); wait for it to end, or use another --out"
            )
        try:  # the holder before us may have removed the file between our open and our lock
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    _HELD[folder] = fd
    return path


def held() -> list[Path]:
    """The folders this process holds locks on, in the order it took them."""
    return list(_HELD)


def holds(folder: str | Path) -> bool:
    """Does this process hold ``folder``'s lock?"""
    return Path(folder).resolve() in _HELD


def release(folder: str | Path) -> None:
    """Remove and unlock ``folder``'s lock file, if this process holds it."""
    folder = Path(folder).resolve()
    fd = _HELD.pop(folder, None)
    if fd is None:
        return
    try:  # removed while still locked, so a waiting process re-checks the file (see acquire)
        (folder / LOCK_NAME).unlink(missing_ok=True)
    finally:
        os.close(fd)


def release_all() -> None:
    """Release every lock this process holds."""
    for folder in list(_HELD):
        release(folder)
