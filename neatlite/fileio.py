"""Files: written atomically with ordinary permissions, and JSON read back with clear errors.

Every file neatlite writes (configs, genomes, checkpoints, statistics, figures) goes through
``atomic_write_bytes``: the data go to a new temporary file in the target's folder (created,
with its parents, if missing), are flushed to disk, and the temporary file is renamed over the
target with ``os.replace``. A reader sees
the old file or the whole new one, never half of one, and a crash leaves the old file intact.

The temporary file ``.{name}.{8 random characters}.tmp`` is created with mode ``0o666`` and the
process umask applies, exactly as for a plain ``open(path, "w")``: under the usual umask 022 the
file is ``rw-r--r--`` (0644). (``tempfile.mkstemp`` would make it private, 0600, and every
renamed file with it.) ``qlearn.fileio`` and ``sim.fileio`` follow the same rule with the same
``(path, data)`` functions (the libraries share no module; tests/test_fileio.py holds the three
to it).

Reading goes the other way, in bounded steps, each raising ``FileReadError`` (the file name
first in its message) that the callers turn into their own error: ``read_limited`` reads a file
in chunks up to a limit of ``neatlite.limits``; ``gunzip_limited`` unpacks gzip data in chunks
up to a limit (a gzip bomb stops there); ``parse_json`` turns bytes into plain data, refusing
invalid UTF-8, invalid or truncated JSON, nesting too deep for the parser, and the non-standard
``NaN``/``Infinity`` literals (neatlite never writes them).

Implements: the project's atomic-write rule (temporary file in the same folder, then replace)
and its error rule (every error names the file).
"""

from __future__ import annotations

import gzip
import io
import json
import os
import zlib
from pathlib import Path
from typing import Any, Protocol

from neatlite import limits
from neatlite.errors import FileReadError

FILE_MODE = 0o666  #: the mode a new file asks for; the umask takes its bits away.
_CHUNK = 1 << 20  #: bytes read at a time


class _Readable(Protocol):
    def read(self, size: int = -1, /) -> bytes: ...


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; the new file's mode is ``0o666`` less the umask.

    Args:
        path: the file to create or replace (its folder is created if need be).
        data: the whole new content.

    Returns:
        ``path``, as a ``Path``.
    """
    target = os.path.abspath(os.fspath(path))
    folder, name = os.path.split(target)
    os.makedirs(folder, exist_ok=True)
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
    return Path(path)


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically, UTF-8 encoded (see ``atomic_write_bytes``)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def _create_temporary(folder: str, name: str) -> tuple[str, int]:
    """A new, exclusively created file ``.{name}.{random}.tmp`` in ``folder``: (path, fd)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = os.path.join(folder, f".{name}.{os.urandom(4).hex()}.tmp")
        try:
            return tmp, os.open(tmp, flags, FILE_MODE)
        except FileExistsError:
            continue


def read_limited(path: str, limit_name: str) -> bytes:
    """The bytes of the file ``path``, read in chunks and refused beyond ``limits.{limit_name}``.

    Raises:
        FileReadError: the file cannot be read or is larger than the limit.
    """
    most = limits.limit(limit_name)
    try:
        with open(path, "rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            if size > most:
                raise FileReadError(path, limits.beyond("file size in bytes", size, limit_name))
            data = _read_chunks(fh, most, path, "file size in bytes", limit_name)
    except OSError as exc:
        raise FileReadError(path, f"cannot read the file ({exc.strerror or exc})") from None
    return data


def gunzip_limited(data: bytes, source: str, limit_name: str) -> bytes:
    """``data`` decompressed from gzip, in chunks, refused beyond ``limits.{limit_name}`` bytes.

    A gzip bomb (a small file that unpacks to gigabytes) is stopped after the limit, never
    unpacked whole.

    Raises:
        FileReadError: not gzip data, corrupt or truncated, or too large unpacked.
    """
    try:
        with gzip.GzipFile(fileobj=io.BytesIO(data), mode="rb") as fh:
            return _read_chunks(fh, limits.limit(limit_name), source, "unzipped size", limit_name)
    except gzip.BadGzipFile:
        raise FileReadError(source, "not gzip data") from None
    except (EOFError, zlib.error) as exc:
        raise FileReadError(source, f"corrupt or truncated gzip data ({exc})") from None


def _read_chunks(fh: _Readable, most: int, source: str, what: str, limit_name: str) -> bytes:
    """Read ``fh`` to its end, 1 MiB at a time, stopping as soon as it passes ``most`` bytes."""
    chunks, total = [], 0
    while chunk := fh.read(_CHUNK):
        total += len(chunk)
        if total > most:
            raise FileReadError(source, limits.beyond(what, total, limit_name) + " at least")
        chunks.append(chunk)
    return b"".join(chunks)


def parse_json(raw: bytes, source: str) -> Any:
    """The JSON value in ``raw`` (the bytes of the file ``source``).

    Raises:
        FileReadError: not UTF-8, not JSON, truncated, nested too deeply, NaN or Infinity.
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
    raise FileReadError(source, f"not a valid JSON file: {detail}")


def _refuse_constant(name: str) -> None:
    raise ValueError(f"{name} is not a JSON number")
