"""Minimal action and observation spaces in the shape of Gymnasium's, with no dependency on it.

``make_gym_env`` converts them to real ``gymnasium.spaces`` when gymnasium is installed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Discrete:
    """The integers ``0 .. n-1``."""

    n: int
    rng: np.random.Generator = field(default_factory=np.random.default_rng, repr=False)
    shape: tuple[int, ...] = ()
    dtype: type = np.int64

    def sample(self) -> int:
        return int(self.rng.integers(self.n))

    def contains(self, x) -> bool:
        try:
            as_int = int(x)
        except (TypeError, ValueError):
            return False
        return as_int == x and 0 <= as_int < self.n

    def seed(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)


@dataclass
class Box:
    """A box ``[low, high]`` of float arrays with a fixed shape and dtype."""

    low: np.ndarray
    high: np.ndarray
    rng: np.random.Generator = field(default_factory=np.random.default_rng, repr=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.low.shape)

    @property
    def dtype(self):
        return self.low.dtype

    def sample(self) -> np.ndarray:
        return self.rng.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def seed(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
