"""Named errors of the simulator: each says which file or argument is wrong and why."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class TrackProblem:
    """One thing wrong with a track.

    Attributes:
        where: the field or part it concerns, as the sidecar names it (``"start.angle"``,
            ``"checkpoints[2]"``, ``"finish_line"``, ``"wall_color"``, ``"aspects.track_width"``),
            or ``"file"``, ``"image"``, ``"walls"`` for the file, the image and its walls.
        message: what is wrong and, where it can, what would be right.
    """

    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


class TrackError(ValueError):
    """A track's image or JSON sidecar is missing, unreadable or inconsistent.

    ``problems`` holds every problem found (empty when the error is not about one track's
    contents, e.g. an unknown track name).
    """

    def __init__(self, message: str, problems: Sequence[TrackProblem] = ()) -> None:
        super().__init__(message)
        self.problems = tuple(problems)

    @classmethod
    def listing(cls, source: str | Path, problems: Sequence[TrackProblem]) -> TrackError:
        """One error for all of ``problems`` of the file ``source``: the file name first, then
        the problem on the same line, or one problem per line when there are several."""
        if len(problems) == 1:
            return cls(f"{source}: {problems[0]}", problems)
        lines = "\n".join(f"  - {p}" for p in problems)
        return cls(f"{source}: {len(problems)} problems:\n{lines}", problems)


class ActionError(ValueError):
    """An action outside the environment's action set."""
