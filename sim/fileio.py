"""The simulator's file reading and writing.

Writes are atomic: a temporary file in the target's folder, flushed to disk (``os.fsync``),
then ``os.replace``, so a reader never sees half a file and a crash leaves the old file intact.

The temporary file ``.{name}.{8 random characters}{suffix}`` is created with mode ``0o666`` and
the process umask applies, exactly as for a plain ``open(path, "w")`` (0644 under umask 022):
``tempfile.mkstemp`` would create it private (0600), which would make every saved image
unreadable to other users. This is ``neatlite.fileio``'s rule and ``qlearn.fileio``'s, with the
same ``(path, data)`` functions (the libraries share no module; tests/test_fileio.py holds the
three to it). ``atomic_path`` is the same write for writers that want a file name (PIL,
pygame), not bytes.

``read_json`` reads the simulator's JSON files (track sidecars, track specs) with one error for
a file that cannot be read and one for a file that is not JSON, each naming the file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from sim.errors import TrackError


def read_json(path: str | os.PathLike, what: str, error: type[Exception] = TrackError) -> Any:
    """The JSON value in the file ``path``, which holds ``what`` (e.g. ``"track file"``).

    Raises:
        error: ``<path>: cannot read <what>: <reason>`` when the file cannot be read or is not
            UTF-8, ``<path>: not valid JSON: <reason, line and column>`` when it does not parse.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read {what}: {exc}") from exc
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{path}: not valid JSON: {exc}") from exc


FILE_MODE = 0o666  #: the mode a new file asks for; the umask takes its bits away.


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[str]:
    """Yield a temporary file name next to ``path``; on success it replaces ``path``.

    ``suffix`` (default: ``path``'s own) lets writers that choose a format by extension, such
    as ``pygame.image.save``, see the right one. What the writer wrote is flushed to disk
    before the rename.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp, fd = _create_temporary(path, suffix or path.suffix or ".tmp")
    os.close(fd)
    try:
        yield str(tmp)
        fd = os.open(tmp, os.O_WRONLY | getattr(os, "O_BINARY", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (its folder is created if need be)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp, fd = _create_temporary(path, ".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8, written as is: no line-end translation) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def _create_temporary(path: Path, suffix: str) -> tuple[Path, int]:
    """A new, exclusively created file ``.{name}.{random}{suffix}`` next to ``path``: (path,
    fd)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = path.with_name(f".{path.name}.{os.urandom(4).hex()}{suffix}")
        try:
            return tmp, os.open(tmp, flags, FILE_MODE)
        except FileExistsError:
            continue
