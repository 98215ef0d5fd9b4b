"""Files: written atomically with ordinary permissions, and JSON read back with clear errors.

Every file neatlite writes (configs, genomes, checkpoints, statistics, figures) goes through
``atomic_write_bytes``: the data go to a new temporary file in the target's folder, are flushed
to disk, and the temporary file is renamed over the target with ``os.replace``. A reader sees
the old file or the whole new one, never half of one, and a crash leaves the old file intact.

The temporary file is created with mode ``0o666`` and the process umask applies, exactly as for
a plain ``open(path, "w")``: under the usual umask 022 the file is ``rw-r--r--`` (0644).
(``tempfile.mkstemp`` would make it private, 0600, and every renamed file with it.)

``parse_json`` turns the bytes of a genome or checkpoint file into plain data, or raises the
caller's error class with a message that starts with the file name: invalid UTF-8, invalid or
truncated JSON, nesting too deep for the parser, and the non-standard ``NaN``/``Infinity``
literals (neatlite never writes them) are all refused.

Implements: the project's atomic-write rule (temporary file in the same folder, then replace)
and its error rule (every error names the file).
"""

from __future__ import annotations

import json
import os
import secrets
from typing import Any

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


def parse_json(raw: bytes, source: str, error: type[Exception]) -> Any:
    """The JSON value in ``raw``; ``error(f"{source}: ...")`` for anything that is not JSON.

    Args:
        raw: the file's bytes (UTF-8 JSON).
        source: the file name, put first in the message.
        error: the exception class to raise (``GenomeFileError``, ``CheckpointError``).
    """
    try:
        return json.loads(raw.decode("utf-8"), parse_constant=_refuse_constant)
    except UnicodeDecodeError as exc:
        detail = f"byte {raw[exc.start]:#04x} at offset {exc.start} is not UTF-8"
    except json.JSONDecodeError as exc:
        detail = f"{exc.msg} (line {exc.lineno}, column {exc.colno})"
        if exc.pos >= len(exc.doc.rstrip()) or exc.msg.startswith("Unterminated string"):
            detail += ": the file ends early (truncated?)"
    except RecursionError:
        detail = "nested too deeply"
    except ValueError as exc:  # NaN/Infinity, or an integer too long to convert
        detail = str(exc)
    raise error(f"{source}: not a valid JSON file: {detail}")


def _refuse_constant(name: str) -> None:
    raise ValueError(f"{name} is not a JSON number")
