"""The simulator's file reading and writing.

Writes are atomic: a temporary file in the target's folder, then ``os.replace``, so a reader
never sees half a file and a crash leaves the old file intact.

The temporary file gets ordinary permissions (``0o666`` less the umask) before it is moved:
``tempfile.mkstemp`` creates it private (0600), which would make every saved image unreadable to
other users.

``read_json`` reads the simulator's JSON files (track sidecars, track specs) with one error for
a file that cannot be read and one for a file that is not JSON, each naming the file.
"""

from __future__ import annotations

import json
import os
import tempfile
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


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[str]:
    """Yield a temporary file name next to ``path``; on success it replaces ``path``.

    ``suffix`` (default: ``path``'s own) lets writers that choose a format by extension, such
    as ``pygame.image.save``, see the right one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.name}.", suffix=suffix or path.suffix or ".tmp"
    )
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> Path:
    """Write bytes to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
    return Path(path)


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write text (UTF-8, LF line ends) to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
    return Path(path)
