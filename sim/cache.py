"""The disk cache of per-track tables: keyed and validated by content, compressed, bounded.

Tables that take a second or more to build (the radar's ray lengths, the crash clearance, the
centre line's arc lengths) are kept between runs as ``.npz`` files in ``cache_dir()``, one file
per table, named by a *content key*: a hash of the wall mask and of every parameter the table
depends on, so that a changed map or parameter can never read another's table.

A file is used only when it is exactly what its reader expects: every array present with the
expected shape and dtype, and the key it was saved under stored inside it. A truncated or
corrupt file, an array of the wrong shape (say a (24, 10, 10) table under a 1920 x 1080 map's
key) or a file of another format version is rebuilt and overwritten, never read.

The folder is bounded: after each write, the least recently used cache files (by modification
time, which a successful read refreshes) are deleted until the cache's own files total at most
``max_bytes()``: 1 GB by default, ``NEATQ_CACHE_MAX_MB`` megabytes when that is set. Files the
cache did not write are never touched.

Implements: our engineering (the study caches nothing).
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import time
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from sim.fileio import atomic_path

DEFAULT_MAX_MB = 1024
"""The cache's size limit when ``NEATQ_CACHE_MAX_MB`` is not set, in megabytes."""

PREFIXES = ("radar-", "course-")
"""File name prefixes of the cache's own files: pruning deletes only these."""

COMPRESS_LEVEL = 1
"""zlib level: the tables are smooth and repetitive, so level 1 already shrinks a radar table
from 100 MB to about 7 MB, at a fraction of the time of the default level 6."""

Expected = Mapping[str, tuple[tuple[int, ...], np.dtype | type]]


def cache_dir() -> Path | None:
    """Where tables are cached: ``$NEATQ_CACHE_DIR``, else ``~/.cache/neat-vs-qlearning``.

    Set ``NEATQ_CACHE_DIR=off`` to disable the disk cache.
    """
    env = os.environ.get("NEATQ_CACHE_DIR")
    if env == "off":
        return None
    return Path(env) if env else Path.home() / ".cache" / "neat-vs-qlearning"


def max_bytes() -> int:
    """The cache's size limit in bytes, from ``NEATQ_CACHE_MAX_MB`` (default ``DEFAULT_MAX_MB``).

    Raises:
        ValueError: the variable is set to something other than a non-negative number.
    """
    return megabytes_from_env("NEATQ_CACHE_MAX_MB", DEFAULT_MAX_MB)


def megabytes_from_env(variable: str, default_mb: float) -> int:
    """A size limit in bytes: the environment ``variable`` read as megabytes, ``default_mb``
    when it is unset or blank.

    Raises:
        ValueError: naming the variable and its value, when that is not a number >= 0.
    """
    raw = os.environ.get(variable)
    if raw is None or raw.strip() == "":
        return int(default_mb * 1024 * 1024)
    try:
        mb = float(raw)
    except ValueError:
        mb = -1.0
    if not mb >= 0:  # also rejects nan
        raise ValueError(f"{variable} must be a non-negative number of MB, got {raw!r}")
    return int(mb * 1024 * 1024)


def content_key(*parts: object) -> str:
    """A short hex digest of ``parts``: arrays by their bytes, shape and dtype, others by repr."""
    h = hashlib.sha1()
    for part in parts:
        if isinstance(part, np.ndarray):
            data = np.packbits(part) if part.dtype == bool else np.ascontiguousarray(part)
            h.update(data.tobytes())
            h.update(repr((part.shape, part.dtype.str)).encode())
        else:
            h.update(repr(part).encode())
        h.update(b"|")
    return h.hexdigest()[:20]


def load(name: str, expected: Expected) -> dict[str, np.ndarray] | None:
    """The arrays saved under ``name``, if its file holds exactly ``expected`` (field -> (shape,
    dtype)) and the key ``name``; None when there is no such file or it fails any check.

    The arrays are read-only views of the decompressed bytes.
    """
    folder = cache_dir()
    path = folder / f"{name}.npz" if folder else None
    if path is None or not path.is_file():
        return None
    try:
        arrays = _read_checked(path, name, expected)
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error):
        return None  # a corrupt cache file is rebuilt, never trusted
    if arrays is None:
        return None
    try:
        os.utime(path)  # recently used: pruned last
    except OSError:
        pass
    return arrays


def _read_checked(path: Path, name: str, expected: Expected) -> dict[str, np.ndarray] | None:
    data = np.load(path, allow_pickle=False)
    if not isinstance(data, np.lib.npyio.NpzFile):
        return None  # a bare .npy (an older format) under this name
    with data:
        fields = {f"{field}.{part}" for field in expected for part in ("shape", "dtype", "zlib")}
        if set(data.files) != fields | {"key"} or str(data["key"]) != name:
            return None
        arrays = {}
        for field, (shape, dtype) in expected.items():
            dtype = np.dtype(dtype)
            if tuple(data[f"{field}.shape"].tolist()) != tuple(shape):
                return None
            if str(data[f"{field}.dtype"]) != dtype.str:
                return None
            raw = zlib.decompress(data[f"{field}.zlib"].tobytes())
            if len(raw) != math.prod(shape) * dtype.itemsize:
                return None
            arrays[field] = np.frombuffer(raw, dtype=dtype).reshape(shape)
    return arrays


def has(name: str) -> bool:
    """Does the cache hold a file under ``name``? Only that it exists: ``load`` still checks
    its content (and a bad file is rebuilt then)."""
    folder = cache_dir()
    return folder is not None and (folder / f"{name}.npz").is_file()


def save(name: str, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` (and the key ``name``) to the cache atomically, then prune it.

    The file is an uncompressed ``.npz`` holding, per array, its shape, its dtype and its
    bytes compressed in one zlib stream (one call to decompress, so loading is fast).
    Never raises for file-system trouble: the cache is an optimisation, and a read-only home
    must not stop a run.
    """
    folder = cache_dir()
    if folder is None:
        return
    members: dict[str, np.ndarray] = {"key": np.array(name)}
    for field, value in arrays.items():
        value = np.ascontiguousarray(value)
        members[f"{field}.shape"] = np.array(value.shape, dtype=np.int64)
        members[f"{field}.dtype"] = np.array(value.dtype.str)
        packed = zlib.compress(value.data, COMPRESS_LEVEL)  # its own bytes, not a copy
        members[f"{field}.zlib"] = np.frombuffer(packed, dtype=np.uint8)
    try:
        with atomic_path(folder / f"{name}.npz") as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **members)  # type: ignore[arg-type]  # numpy stubs: kwds are arrays
        prune(folder, max_bytes(), keep=f"{name}.npz")
    except OSError:
        pass


def cache_files(folder: Path) -> list[Path]:
    """The cache's own files in ``folder`` (names starting with one of ``PREFIXES``)."""
    if not folder.is_dir():
        return []
    return [p for p in folder.iterdir() if p.is_file() and p.name.startswith(PREFIXES)]


def prune(folder: Path, limit: int, keep: str | None = None) -> list[Path]:
    """Delete the least recently used cache files until they total at most ``limit`` bytes;
    the file named ``keep`` (the one just written) goes last. Returns the deleted paths."""
    entries = []
    for path in cache_files(folder):
        try:
            stat = path.stat()
        except OSError:
            continue
        entries.append((path.name == keep, stat.st_mtime, stat.st_size, path))
    total = sum(size for _, _, size, _ in entries)
    deleted = []
    for _, _, size, path in sorted(entries, key=lambda e: (e[0], e[1])):
        if total <= limit:
            break
        try:
            path.unlink()
        except OSError:
            continue
        total -= size
        deleted.append(path)
    return deleted


class BuildProgress:
    """A progress line on stderr while a table builds: rewritten in place on a terminal, else
    one line when the build starts and one when it ends (so logs stay readable)."""

    def __init__(self, what: str, stream=None):
        self.what = what
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._width = 0

    def __enter__(self) -> BuildProgress:
        self.start = time.perf_counter()
        line = f"sim: building the {self.what}..."
        self._width = len(line)
        self._write(line + ("" if self.tty else "\n"))
        return self

    def __call__(self, done: int, total: int) -> None:
        """Report ``done`` of ``total`` steps (on a terminal only)."""
        if self.tty:
            line = f"sim: building the {self.what}: {done}/{total}"
            self._width = max(self._width, len(line))
            self._write("\r" + line.ljust(self._width))

    def __exit__(self, error_type, *_) -> None:
        if error_type is not None:  # the build failed: end the line, let the error speak
            self._write("\n" if self.tty else "")
            return
        line = f"sim: built the {self.what} in {time.perf_counter() - self.start:.1f} s"
        self._write(("\r" if self.tty else "") + line.ljust(self._width) + "\n")

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):
            pass  # a closed or broken stderr must not stop a build
