"""Writing files atomically, with ordinary permissions: neatlite's one way to write a file.

Every file neatlite writes (configs, genomes, checkpoints, statistics, figures) goes through
``atomic_write_bytes``: the data go to a new temporary file in the target's folder, are flushed
to disk, and the temporary file is renamed over the target with ``os.replace``. A reader sees
the old file or the whole new one, never half of one, and a crash leaves the old file intact.

The temporary file is created with mode ``0o666`` and the process umask applies, exactly as for
a plain ``open(path, "w")``: under the usual umask 022 the file is ``rw-r--r--`` (0644).
(``tempfile.mkstemp`` would make it private, 0600, and every renamed file with it.)

Implements: the project's atomic-write rule (temporary file in the same folder, then replace).
"""

from __future__ import annotations

import os
import secrets

FILE_MODE = 0o666  #: the mode a new file asks for; the umask takes its bits away.


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically; the new file's mode is ``0o666`` less the umask.

    Args:
        path: the file to create or replace (its folder must exist).
        data: the whole new content.
    """
    target = os.path.abspath(os.fspath(path))
    folder, name = os.path.split(target)
    tmp, fd = _create_temporary(folder, name)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically, UTF-8 encoded (see ``atomic_write_bytes``)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _create_temporary(folder: str, name: str) -> tuple[str, int]:
    """A new, exclusively created file ``.{name}.{random}.tmp`` in ``folder``: (path, fd)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = os.path.join(folder, f".{name}.{secrets.token_hex(6)}.tmp")
        try:
            return tmp, os.open(tmp, flags, FILE_MODE)
        except FileExistsError:
            continue
