"""Atomic file writes: a temporary file in the target's directory, then ``os.replace``.

A reader never sees a half-written file, and a crash mid-write leaves the old file intact. The
data are flushed to disk (``os.fsync``) before the rename.

The temporary file ``.{name}.{8 random characters}.tmp`` is created with mode ``0o666`` and the
process umask applies, exactly as for a plain ``open(path, "w")`` (0644 under umask 022);
``tempfile.mkstemp`` would make it private (0600). This is ``neatlite.fileio``'s rule and
``sim.fileio``'s, with the same ``(path, data)`` functions (the libraries share no module;
tests/test_fileio.py holds the three to it).
"""

from __future__ import annotations

import os
from pathlib import Path

FILE_MODE = 0o666  #: the mode a new file asks for; the umask takes its bits away.


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (its folder is created if need be)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp, fd = _create_temporary(path)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def _create_temporary(path: Path) -> tuple[Path, int]:
    """A new, exclusively created file ``.{name}.{random}.tmp`` next to ``path``: (path, fd)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = path.with_name(f".{path.name}.{os.urandom(4).hex()}.tmp")
        try:
            return tmp, os.open(tmp, flags, FILE_MODE)
        except FileExistsError:
            continue
