"""Named errors of neatlite. Every one is a ``ValueError`` and says what is wrong and where.

Implements: the project's error contract (docs/CONTRACTS.md, "Errors").
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class NeatliteError(ValueError):
    """Base class of every error neatlite raises on bad input."""


class ConfigError(NeatliteError):
    """A configuration key, value, type or section is wrong.

    Attributes:
        section: the INI section (``"DefaultGenome"``, ...) or ``None``.
        key: the offending key or ``None``.
        value: the offending value (as given) or ``None``.
        allowed: a human-readable description of what would be right.
        filename: the INI file, when the config was read from one.
    """

    def __init__(
        self,
        message: str,
        *,
        section: str | None = None,
        key: str | None = None,
        value: object = None,
        allowed: str | None = None,
        filename: str | None = None,
    ) -> None:
        self.section, self.key, self.value = section, key, value
        self.allowed, self.filename = allowed, filename
        where = f"{filename}: " if filename else ""
        if section is not None:
            where += f"[{section}] "
        if key is not None:
            where += f"{key} = {value!r}: "
        text = where + message
        if allowed:
            text += f" (allowed: {allowed})"
        super().__init__(text)

    def with_filename(self, filename: str) -> ConfigError:
        """Return the same error, now naming the file it came from."""
        msg = str(self)
        prefix_len = len(f"{self.filename}: ") if self.filename else 0
        err = ConfigError.__new__(ConfigError)
        err.section, err.key, err.value = self.section, self.key, self.value
        err.allowed, err.filename = self.allowed, filename
        ValueError.__init__(err, f"{filename}: {msg[prefix_len:]}")
        return err


class FileReadError(NeatliteError):
    """A file cannot be read, is too large, or is not what it should be (``neatlite.fileio``).

    The readers of genomes, checkpoints and configs turn it into their own error.

    Attributes:
        path: the file.
        reason: what is wrong, without the file name.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(f"{path}: {reason}")


class GenomeFileError(NeatliteError):
    """A genome JSON file is corrupt, foreign, or does not fit the config."""


class GenomeError(NeatliteError):
    """A genome breaks one of its invariants (see ``Genome.validate``)."""


class CheckpointError(NeatliteError):
    """A checkpoint file is missing, corrupt, or not a neatlite checkpoint."""


class FitnessError(NeatliteError):
    """A fitness function left a genome's fitness unset or non-finite."""


class CompleteExtinctionError(RuntimeError):
    """Every species went stagnant and ``reset_on_extinction`` is false."""


def close_matches(word: str, candidates: Iterable[str]) -> str:
    """Return ``"; did you mean 'x'?"`` for the closest candidate, or an empty string."""
    found = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean {found[0]!r}?" if found else ""
