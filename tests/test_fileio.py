"""The three libraries' atomic writers are one rule written three times (neatlite, qlearn and
sim share no module): the same ``(path, data)`` functions, the mode a plain ``open()`` gives a
new file, a missing folder created with its parents, fsync then ``os.replace``, the old file
intact after a failed write, and temporary names that ``study.runs.remove_stale_temps``
recognises."""

import os
import stat

import pytest

from neatlite import fileio as neatlite_fileio
from qlearn import fileio as qlearn_fileio
from sim import fileio as sim_fileio
from study.runs import _TEMP_NAME


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("fileio", [neatlite_fileio, qlearn_fileio, sim_fileio],
                         ids=["neatlite", "qlearn", "sim"])  # fmt: skip
def test_each_library_writes_atomically_by_one_rule(fileio, tmp_path, monkeypatch):
    old_mask = os.umask(0o022)
    try:
        for mask in (0o022, 0o077, 0o002):
            os.umask(mask)
            plain = tmp_path / f"plain-{mask:o}.txt"
            with open(plain, "w") as fh:
                fh.write("x")
            written = fileio.atomic_write_bytes(tmp_path / f"bytes-{mask:o}.bin", b"\x00\xffx")
            text = fileio.atomic_write_text(tmp_path / f"text-{mask:o}.txt", "é\nline\r\n")
            assert written.read_bytes() == b"\x00\xffx"
            assert text.read_bytes() == "é\nline\r\n".encode()  # UTF-8, line ends as given
            assert _mode(written) == _mode(text) == _mode(plain) == 0o666 & ~mask
    finally:
        os.umask(old_mask)

    nested = tmp_path / "new" / "deeper"  # neither folder exists yet
    assert fileio.atomic_write_bytes(nested / "a.bin", b"a").read_bytes() == b"a"
    assert fileio.atomic_write_text(tmp_path / "other" / "b.txt", "b").read_text() == "b"
    assert sorted(p.name for p in nested.iterdir()) == ["a.bin"]  # no temporary left there

    target = tmp_path / "data.txt"
    fileio.atomic_write_text(target, "old")
    replaced, synced = [], []
    real_replace, real_fsync = os.replace, os.fsync
    monkeypatch.setattr(os, "replace", lambda a, b: (replaced.append(a), real_replace(a, b)))
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real_fsync(fd)))
    fileio.atomic_write_text(target, "new")
    assert target.read_text() == "new" and len(synced) == len(replaced) == 1
    assert _TEMP_NAME.match(os.path.basename(replaced[0]))  # a killed write is cleaned up

    def disk_full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", disk_full)
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(OSError, match="No space"):
        fileio.atomic_write_bytes(target, b"newer")
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no temporary left
