"""History: what a training or evaluation run produced, one entry per episode.

Columns: ``returns`` (total reward), ``lengths`` (steps), ``terminated``, ``truncated``,
``epsilons`` and ``alphas`` (None in evaluation) and ``infos`` (the env's ``info`` dict at the
episode's last step). The entries are consecutive episodes, the first one numbered
``first_episode`` (the learner's episode count when the run started: 0 for a fresh learner).
``meta`` holds the run's settings, written next to the results.

An application keeping its own training log (one row per episode, saved as it goes, restored
on resume) can use ``EpisodeRecord.to_row`` for the rows, ``History.from_rows`` to restore
them, and ``train(..., history=restored)`` to extend them.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from qlearn.errors import QLearnError
from qlearn.fileio import atomic_write_text
from qlearn.schedules import Schedule, schedule_to_dict

_COLUMNS = ("returns", "lengths", "terminated", "truncated", "epsilons", "alphas")


@dataclass(frozen=True)
class EpisodeRecord:
    """What one episode produced; passed to callbacks and stored in the History."""

    episode: int
    total_reward: float
    length: int
    terminated: bool
    truncated: bool
    epsilon: float | None
    alpha: float | None
    info: dict[str, Any] = field(default_factory=dict)

    def to_row(self, info_keys: Sequence[str] | None = None) -> dict[str, Any]:
        """The episode as one flat row: ``episode``, ``return``, ``length``, ``terminated``,
        ``truncated``, ``epsilon``, ``alpha``, then info fields.

        Args:
            info_keys: The info fields to add, in this order (None for a field the info lacks);
                None adds every scalar info field, in the info's order.
        """
        row: dict[str, Any] = {
            "episode": self.episode,
            "return": self.total_reward,
            "length": self.length,
            "terminated": self.terminated,
            "truncated": self.truncated,
            "epsilon": self.epsilon,
            "alpha": self.alpha,
        }
        if info_keys is None:
            row.update({k: v for k, v in _jsonable(self.info).items() if _scalar(v)})
        else:
            row.update({key: self.info.get(key) for key in info_keys})
        return row


_ROW_FIELDS = ("episode", "return", "length", "terminated", "truncated", "epsilon", "alpha")


@dataclass
class History:
    """Per-episode results of a run, with CSV/JSON export (``qlearn.plots`` draws the study's
    two figures from it)."""

    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    terminated: list[bool] = field(default_factory=list)
    truncated: list[bool] = field(default_factory=list)
    epsilons: list[float | None] = field(default_factory=list)
    alphas: list[float | None] = field(default_factory=list)
    infos: list[dict[str, Any]] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)
    first_episode: int = 0

    def append(self, record: EpisodeRecord) -> None:
        """Adds one episode: the next one, ``first_episode + len(self)``.

        Raises:
            QLearnError: The record is numbered otherwise (a gap or a repeat in the log).
        """
        expected = self.first_episode + len(self)
        if record.episode != expected:
            raise QLearnError(
                f"episode {record.episode} does not follow this History, whose next episode "
                f"is {expected}"
            )
        self.returns.append(float(record.total_reward))
        self.lengths.append(int(record.length))
        self.terminated.append(bool(record.terminated))
        self.truncated.append(bool(record.truncated))
        self.epsilons.append(record.epsilon)
        self.alphas.append(record.alpha)
        self.infos.append(dict(record.info))

    def extend(self, records: Sequence[EpisodeRecord]) -> None:
        """Adds several episodes at once, as ``append`` adds each (one column at a time).

        Raises:
            QLearnError: The records are not the next episodes, in order (naming the first
                that is out of place); nothing is added then.
        """
        expected = self.first_episode + len(self)
        for k, record in enumerate(records):
            if record.episode != expected + k:
                raise QLearnError(
                    f"episode {record.episode} does not follow this History, whose next "
                    f"episode is {expected + k}"
                )
        self.returns += [float(r.total_reward) for r in records]
        self.lengths += [int(r.length) for r in records]
        self.terminated += [bool(r.terminated) for r in records]
        self.truncated += [bool(r.truncated) for r in records]
        self.epsilons += [r.epsilon for r in records]
        self.alphas += [r.alpha for r in records]
        self.infos += [dict(r.info) for r in records]

    def __len__(self) -> int:
        return len(self.returns)

    def record(self, k: int) -> EpisodeRecord:
        """The ``k``-th entry (0-based, negative from the end) as an EpisodeRecord."""
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(f"History has {len(self)} episodes, no entry {k}")
        return EpisodeRecord(
            self.first_episode + k,
            self.returns[k],
            self.lengths[k],
            self.terminated[k],
            self.truncated[k],
            self.epsilons[k],
            self.alphas[k],
            self.infos[k],
        )

    def records(self) -> Iterator[EpisodeRecord]:
        """Every entry as an EpisodeRecord, in order."""
        return (self.record(k) for k in range(len(self)))

    @classmethod
    def from_rows(
        cls,
        rows: Sequence[Mapping[str, Any]],
        info_keys: Sequence[str] = (),
        meta: dict[str, Any] | None = None,
    ) -> History:
        """Rebuilds a History from rows written by ``EpisodeRecord.to_row`` (e.g. a training log
        read back on resume); ``info_keys`` name the row fields that go back into ``infos``.

        Raises:
            QLearnError: A row lacks a field, or the episodes are not consecutive (naming the
                row).
        """
        first = rows[0]["episode"] if rows and "episode" in rows[0] else 0
        history = cls(meta=dict(meta or {}), first_episode=first)
        for k, row in enumerate(rows):
            missing = [key for key in (*_ROW_FIELDS, *info_keys) if key not in row]
            if missing:
                raise QLearnError(f"row {k}: no field {missing[0]!r} (has {sorted(row)})")
            record = EpisodeRecord(
                episode=row["episode"],
                total_reward=row["return"],
                length=row["length"],
                terminated=row["terminated"],
                truncated=row["truncated"],
                epsilon=row["epsilon"],
                alpha=row["alpha"],
                info={key: row[key] for key in info_keys},
            )
            try:
                history.append(record)
            except QLearnError as exc:
                raise QLearnError(f"row {k}: {exc}") from exc
        return history

    def window_means(self, window: int = 100) -> tuple[np.ndarray, np.ndarray]:
        """Mean return of consecutive blocks of ``window`` episodes (the last may be shorter).

        Returns:
            (episode number at the end of each block, 1-based; mean return of the block).

        Implements: the study, Q-Learning training figure (average reward per 100 episodes).
        """
        if window < 1:
            raise QLearnError(f"window must be >= 1, got {window}")
        r = np.asarray(self.returns, dtype=float)
        if r.size == 0:
            return np.zeros(0, dtype=int), np.zeros(0)
        starts = np.arange(0, len(r), window)
        ends = np.minimum(starts + window, len(r))
        return ends, np.add.reduceat(r, starts) / (ends - starts)

    def summary(self) -> dict[str, float]:
        """Mean, standard deviation, min and max of the returns, and the mean length."""
        if not self.returns:
            return {"episodes": 0}
        r = np.asarray(self.returns, dtype=float)
        return {
            "episodes": len(r),
            "mean_return": float(r.mean()),
            "std_return": float(r.std()),
            "min_return": float(r.min()),
            "max_return": float(r.max()),
            "mean_length": float(np.mean(self.lengths)),
        }

    # --- files ------------------------------------------------------------------------------

    def rows(self) -> list[dict[str, Any]]:
        """One dict per episode: the columns plus every scalar info field."""
        rows = []
        for k in range(len(self)):
            row = {"episode": self.first_episode + k, **{c: getattr(self, c)[k] for c in _COLUMNS}}
            row.update({key: v for key, v in _jsonable(self.infos[k]).items() if _scalar(v)})
            rows.append(row)
        return rows

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Writes one row per episode (columns, then info fields in first-seen order)."""
        rows = self.rows()
        names = list(dict.fromkeys(key for row in rows for key in row)) or ["episode"]
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        return atomic_write_text(path, buffer.getvalue())

    def to_json(self, path: str | os.PathLike) -> Path:
        """Writes ``meta`` and every column (infos included) as one JSON object."""
        data = {"meta": self.meta, **{c: getattr(self, c) for c in _COLUMNS}}
        data["infos"] = self.infos
        data["first_episode"] = self.first_episode
        return atomic_write_text(path, json.dumps(_jsonable(data), indent=1))

    @classmethod
    def from_json(cls, path: str | os.PathLike) -> History:
        """Reads a file written by ``to_json``.

        Raises:
            QLearnError: Missing, corrupt or inconsistent file.
        """
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
            history = cls(meta=data["meta"], infos=data["infos"])
            history.first_episode = int(data.get("first_episode", 0))  # older files: 0
            for c in _COLUMNS:
                setattr(history, c, list(data[c]))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise QLearnError(f"{path}: not a History JSON file ({exc!r})") from exc
        lengths = {len(getattr(history, c)) for c in (*_COLUMNS, "infos")}
        if len(lengths) != 1:
            raise QLearnError(f"{path}: History columns have different lengths {lengths}")
        return history


def run_meta(
    mode: str,
    episodes: int,
    max_steps: int | None,
    seed: int | None,
    learner: dict[str, Any],
    schedules: tuple[Schedule | None, Schedule | None] = (None, None),
) -> dict[str, Any]:
    """A run's settings, stored next to its results (CleanRL style).

    Args:
        mode: "train" or "evaluate".
        episodes: The loop's number of episodes.
        max_steps: The loop's step limit per episode.
        seed: The loop's seed.
        learner: The learner's ``state_shape``, ``n_actions``, ``gamma``, ``alpha``,
            ``epsilon``, ``initial_value`` and ``episodes_trained`` when the run starts.
        schedules: The epsilon and alpha schedules of a training run.
    """
    described = [_describe(s) if mode == "train" else None for s in schedules]
    return {
        "mode": mode,
        "episodes": episodes,
        "max_steps": max_steps,
        "seed": seed,
        "state_shape": list(learner["state_shape"]),
        "n_actions": learner["n_actions"],
        "gamma": learner["gamma"],
        "alpha": learner["alpha"],
        "epsilon": learner["epsilon"],
        "initial_value": learner["initial_value"],
        "epsilon_schedule": described[0],
        "alpha_schedule": described[1],
        "episodes_trained_before": learner["episodes_trained"],
    }


def _describe(schedule: Schedule | None) -> dict | str | None:
    if schedule is None:
        return None
    return schedule_to_dict(schedule) or repr(schedule)


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, (bool, int, float, str))


def _jsonable(value: Any) -> Any:
    """``value`` with numpy scalars/arrays turned into Python numbers/lists, NaN into None."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)
