"""A block-buffered view of a ``numpy.random.Generator`` for the many tiny draws of NEAT.

Reproduction makes thousands of draws of one or a few numbers per generation; each call into
numpy costs far more than the number itself. ``BufferedRandom`` draws uniforms and standard
normals in blocks and hands them out in order. It offers the subset of the ``Generator`` API
that neatlite uses (``random``, ``standard_normal``, ``permutation``), so every function that
takes a generator also takes this.

Determinism: the numbers handed out depend only on the generator's state and the sequence of
requests, so the same seed still gives the same run, bit for bit. The unused rest of a block is
discarded when the buffer is dropped (the Population drops it at the end of each
reproduction), so the generator state saved in a checkpoint is all a resumed run needs.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np


class Random(Protocol):
    """What neatlite draws random numbers from: a ``numpy.random.Generator`` or a
    ``BufferedRandom`` (the three methods neatlite uses, with the Generator's meaning).

    ``random()`` and ``standard_normal()`` give one float; with ``size`` an array of them.
    """

    def random(self, size: Any = None) -> Any: ...

    def standard_normal(self, size: Any = None) -> Any: ...

    def permutation(self, x: Any) -> Any: ...


class BufferedRandom:
    """Uniform and normal draws from ``rng``, fetched ``block`` at a time.

    Args:
        rng: the run's generator.
        block: numbers fetched per refill.

    Implements: fast, reproducible draws from one seeded Generator.
    """

    def __init__(self, rng: np.random.Generator, block: int = 2048) -> None:
        self.rng = rng
        self.block = block
        self._uniform = np.empty(0)
        self._uniform_list: list[float] = []
        self._u = 0
        self._normal = np.empty(0)
        self._normal_list: list[float] = []
        self._n = 0

    def random(self, size: int | None = None):
        """One uniform float in [0, 1), or an array of ``size`` of them."""
        count = 1 if size is None else size
        if self._u + count > len(self._uniform_list):
            self._uniform = self.rng.random(max(self.block, count))
            self._uniform_list = self._uniform.tolist()
            self._u = 0
        start = self._u
        self._u += count
        if size is None:
            return self._uniform_list[start]
        return self._uniform[start : start + count]

    def standard_normal(self, size: int | None = None):
        """One standard normal float, or an array of ``size`` of them."""
        count = 1 if size is None else size
        if self._n + count > len(self._normal_list):
            self._normal = self.rng.standard_normal(max(self.block, count))
            self._normal_list = self._normal.tolist()
            self._n = 0
        start = self._n
        self._n += count
        if size is None:
            return self._normal_list[start]
        return self._normal[start : start + count]

    def permutation(self, n: int) -> np.ndarray:
        """A random permutation of ``range(n)`` (drawn from the generator directly)."""
        return self.rng.permutation(n)
