"""Buffered uniform random numbers: one stream per learner (or env), with a public state.

A Q-learner draws one or two uniform numbers per step. Asking the ``numpy.random.Generator``
for them one at a time costs more than the rest of the step, so the stream draws ``block``
numbers at once and hands them out one by one. The rule that makes runs reproducible, bit for
bit, is the refill rule: a new block is drawn only when a number is needed and none is left.

``BufferedUniform`` is one stream (``QLearner``, ``TabularEnv``). ``BufferedUniforms`` is K
independent streams in one array (``BatchQLearner``, ``TabularVectorEnv``); stream k hands out
exactly the numbers a ``BufferedUniform`` with the same generator would, in the same blocks.
Both have ``state()`` (JSON-ready: the bit generator's state plus the numbers drawn but not yet
used) and ``from_state``, so a saved learner continues its random sequence exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from qlearn.errors import QLearnError

BLOCK = 4096
"""Numbers drawn per refill by a learner's stream."""

BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")
"""The numpy bit generators a saved state may name."""


def as_generator(seed: int | np.random.Generator | None) -> np.random.Generator:
    """``seed`` itself if it is a Generator (used, not copied), else ``default_rng(seed)``."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def generator_state(rng: np.random.Generator) -> dict[str, Any]:
    """The generator's bit generator name and state, JSON-ready."""
    bit_generator = rng.bit_generator
    return {"bit_generator": type(bit_generator).__name__, "state": bit_generator.state}


def generator_from_state(state: dict[str, Any]) -> np.random.Generator:
    """Inverse of ``generator_state``.

    Raises:
        QLearnError: An unknown bit generator name or a state numpy refuses.
    """
    name = state.get("bit_generator") if isinstance(state, dict) else None
    if name not in BIT_GENERATORS:
        raise QLearnError(f"unknown bit generator {name!r}; expected one of {BIT_GENERATORS}")
    bit_generator = getattr(np.random, name)()
    try:
        bit_generator.state = state["state"]
    except (KeyError, TypeError, ValueError) as exc:
        raise QLearnError(f"invalid {name} state: {exc}") from exc
    return np.random.Generator(bit_generator)


def _check_pending(pending: Any, block: int) -> list[float]:
    values = np.asarray(pending, dtype=float)
    if values.ndim != 1 or len(values) > block:
        raise QLearnError(
            f"pending uniforms must be a 1-D list of at most {block} numbers, "
            f"got shape {values.shape}"
        )
    if not ((values >= 0.0) & (values < 1.0)).all():
        raise QLearnError("pending uniforms must all lie in [0, 1)")
    return values.tolist()


class BufferedUniform:
    """Uniform numbers in [0, 1) from ``rng``, drawn ``block`` at a time.

    Args:
        rng: The generator the numbers come from (used, not copied).
        block: Numbers drawn per refill.
        pending: Numbers already drawn but not yet used, in the order they will be used.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        block: int = BLOCK,
        pending: Sequence[float] | np.ndarray = (),
    ) -> None:
        self.rng = rng
        self.block = block
        self._stack = _check_pending(pending, block)[::-1]  # next number at the end

    def next(self) -> float:
        """The next number; refills the buffer first if it is empty."""
        if not self._stack:
            self._stack = self.rng.random(self.block).tolist()[::-1]
        return self._stack.pop()

    def below(self, n: int) -> int:
        """A uniform integer in ``0..n-1`` from one number (``u * n`` can round up to n)."""
        return min(int(self.next() * n), n - 1)

    def pending(self) -> list[float]:
        """The numbers drawn but not yet used, in the order they will be used."""
        return self._stack[::-1]

    def state(self) -> dict[str, Any]:
        """JSON-ready state: ``bit_generator``, ``state``, ``block`` and ``pending``."""
        return {**generator_state(self.rng), "block": self.block, "pending": self.pending()}

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> BufferedUniform:
        """The stream ``state()`` describes, continuing exactly where it was."""
        block = state.get("block", BLOCK)
        return cls(generator_from_state(state), block, state.get("pending", ()))


class BufferedUniforms:
    """K independent buffered streams; stream k behaves exactly as ``BufferedUniform(rngs[k])``.

    The buffer is one array ``(K, block)``; stream k's next number is ``buffer[k, position[k]]``,
    and stream k is refilled (``rngs[k].random(block)``) only when it needs a number and has none
    left, as ``BufferedUniform`` is.

    Args:
        rngs: One generator per stream (used, not copied).
        block: Numbers drawn per refill.
    """

    def __init__(self, rngs: Sequence[np.random.Generator], block: int = BLOCK) -> None:
        self.rngs = list(rngs)
        self.block = block
        self.buffer = np.zeros((len(self.rngs), block))
        self.position = np.full(len(self.rngs), block, dtype=np.int64)  # all empty
        self._every = np.arange(len(self.rngs))

    def __len__(self) -> int:
        return len(self.rngs)

    def take(self, streams: np.ndarray | None = None) -> np.ndarray:
        """The next number of each stream in ``streams`` (distinct indices; None: all), (n,)."""
        if streams is None:
            where = self.position
            if where.max() == self.block:
                self._refill(np.flatnonzero(where == self.block))
            numbers = self.buffer[self._every, where]
            where += 1
            return numbers
        where = self.position[streams]
        if where.max(initial=0) == self.block:
            self._refill(streams[where == self.block])
            where = self.position[streams]
        self.position[streams] = where + 1
        return self.buffer[streams, where]

    def _refill(self, streams: np.ndarray) -> None:
        for k in streams.tolist():
            self.buffer[k] = self.rngs[k].random(self.block)
            self.position[k] = 0

    def below(self, streams: np.ndarray | None, n: np.ndarray | int) -> np.ndarray:
        """A uniform integer in ``0..n-1`` per stream, as ``BufferedUniform.below``."""
        return np.minimum((self.take(streams) * n).astype(np.int64), np.asarray(n) - 1)

    def stream(self, k: int) -> BufferedUniform:
        """An independent copy of stream k as a ``BufferedUniform`` (generator and pending)."""
        rng = generator_from_state(generator_state(self.rngs[k]))
        return BufferedUniform(rng, self.block, self.buffer[k, self.position[k] :])

    @classmethod
    def from_streams(cls, streams: Sequence[BufferedUniform]) -> BufferedUniforms:
        """K streams continuing copies of the given ones (generators and pending numbers).

        Raises:
            QLearnError: The streams have different block sizes.
        """
        blocks = {s.block for s in streams}
        if len(blocks) > 1:
            raise QLearnError(f"streams have different block sizes {sorted(blocks)}")
        rngs = [generator_from_state(generator_state(s.rng)) for s in streams]
        batch = cls(rngs, blocks.pop() if blocks else BLOCK)
        for k, s in enumerate(streams):
            batch.set_pending(k, s.pending())
        return batch

    def reseed(self, k: int, rng: np.random.Generator) -> None:
        """Stream k starts over from ``rng``, with nothing pending."""
        self.rngs[k] = rng
        self.position[k] = self.block

    def set_pending(self, k: int, pending: Sequence[float] | np.ndarray) -> None:
        """Makes ``pending`` the next numbers of stream k (at most ``block`` of them)."""
        values = _check_pending(pending, self.block)
        start = self.block - len(values)
        self.buffer[k, start:] = values
        self.position[k] = start

    def state(self, k: int) -> dict[str, Any]:
        """Stream k's state, in ``BufferedUniform.state``'s form."""
        return self.stream(k).state()
