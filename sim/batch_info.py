"""``BatchInfo``: the ``info`` of one ``BatchRace`` step, each array computed when it is read.

A driver that reads none of ``info`` (a NEAT generation, a benchmark) should not pay for
sixteen arrays per step, and one that reads two should pay for two. So a step takes one
snapshot of the car state (three copies: ``BatchRace``'s float, integer and flag blocks,
``sim.batch_kernel.REAL``, ``WHOLE`` and ``FLAG``), and ``BatchInfo`` builds an array from the
snapshot the first time its key is read, then keeps it. The values are those of the step that
returned the mapping, however many steps the caller takes before reading them; each array is
the caller's own (a new array, as in a dict of copies).

Implements: Gymnasium's ``info`` of a vector environment (a mapping of arrays over cars),
computed lazily (our engineering).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import NamedTuple

import numpy as np

from sim import batch_kernel as k

KEYS = (
    *("distance", "speed", "angle", "x", "y", "checkpoints", "next_checkpoint", "laps"),
    *("steps", "crashed", "finished", "progress", "step_progress", "lap_progress"),
    *("lap_steps", "lap_time"),
)
"""``RaceEnv``'s info keys that ``BatchRace`` reports (all but ``lap_times``), in order."""


class InfoTables(NamedTuple):
    """What turns a ``BatchRace``'s state into its info, besides the state itself."""

    half: float  # half the car's size: a centre is the sprite's corner plus ``half``
    turn_step: int  # degrees per heading index
    heading_of: np.ndarray  # int64 [motion]: the heading index of each motion index
    speed_of: np.ndarray  # int64 [motion]: the speed of each motion index


class BatchInfo(Mapping):
    """A read-only mapping ``key -> array over cars`` with ``RaceEnv``'s info keys (``KEYS``).

    Args:
        real: a copy of the step's float64 state block (rows ``batch_kernel.REAL``).
        whole: a copy of its int64 block (rows ``batch_kernel.WHOLE``).
        flag: a copy of its bool block (rows ``batch_kernel.FLAG``).
        tables: the car's constants the info needs.
    """

    __slots__ = ("_real", "_whole", "_flag", "_tables", "_values")

    def __init__(self, real, whole, flag, tables: InfoTables):
        self._real, self._whole, self._flag = real, whole, flag
        self._tables = tables
        self._values: dict[str, np.ndarray] = {}

    def __getitem__(self, key: str) -> np.ndarray:
        value = self._values.get(key)
        if value is None:
            if key not in KEYS:
                raise KeyError(key)
            value = self._values[key] = self._compute(key)
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(KEYS)

    def __len__(self) -> int:
        return len(KEYS)

    def __repr__(self) -> str:
        return f"BatchInfo({dict(self)!r})"

    def copy(self) -> dict[str, np.ndarray]:
        """Every array, computed now, in a plain dict."""
        return dict(self)

    def _compute(self, key: str) -> np.ndarray:
        real, whole, flag = self._real, self._whole, self._flag
        half, turn_step, heading_of, speed_of = self._tables
        if key == "speed":
            return speed_of[whole[k.MOTION]]
        if key == "angle":
            return heading_of[whole[k.MOTION]] * turn_step
        if key == "x":
            return real[k.PX] + half
        if key == "y":
            return real[k.PY] + half
        if key == "crashed":
            return ~flag[k.ALIVE]
        if key == "lap_steps":
            return whole[k.STEPS] - whole[k.LAP_START]
        if key in k.REAL:
            return real[k.REAL.index(key)].copy()
        if key in k.WHOLE:
            return whole[k.WHOLE.index(key)].copy()
        return flag[k.FLAG.index(key)].copy()
