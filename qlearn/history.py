"""History: what a training or evaluation run produced, one entry per episode.

Columns: ``returns`` (total reward), ``lengths`` (steps), ``terminated``, ``truncated``,
``epsilons`` and ``alphas`` (None in evaluation) and ``infos`` (the env's ``info`` dict at the
episode's last step). ``meta`` holds the run's settings, written next to the results.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from qlearn import plots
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


@dataclass
class History:
    """Per-episode results of a run, with CSV/JSON export and the study's two plots."""

    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    terminated: list[bool] = field(default_factory=list)
    truncated: list[bool] = field(default_factory=list)
    epsilons: list[float | None] = field(default_factory=list)
    alphas: list[float | None] = field(default_factory=list)
    infos: list[dict[str, Any]] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)

    def append(self, record: EpisodeRecord) -> None:
        """Adds one episode."""
        self.returns.append(float(record.total_reward))
        self.lengths.append(int(record.length))
        self.terminated.append(bool(record.terminated))
        self.truncated.append(bool(record.truncated))
        self.epsilons.append(record.epsilon)
        self.alphas.append(record.alpha)
        self.infos.append(dict(record.info))

    def __len__(self) -> int:
        return len(self.returns)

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
            row = {"episode": k, **{c: getattr(self, c)[k] for c in _COLUMNS}}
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
            for c in _COLUMNS:
                setattr(history, c, list(data[c]))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise QLearnError(f"{path}: not a History JSON file ({exc!r})") from exc
        lengths = {len(getattr(history, c)) for c in (*_COLUMNS, "infos")}
        if len(lengths) != 1:
            raise QLearnError(f"{path}: History columns have different lengths {lengths}")
        return history

    # --- plots ------------------------------------------------------------------------------

    def plot_training(self, path: str | os.PathLike, window: int = 100, title: str = "") -> Path:
        """Saves the study's training figure (``qlearn.plots.plot_training``)."""
        return plots.plot_training(self, path, window, title)

    def plot_inference(self, path: str | os.PathLike, title: str = "") -> Path:
        """Saves the study's inference figure (``qlearn.plots.plot_inference``)."""
        return plots.plot_inference(self, path, title)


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
