"""A learner's random stream, fed to the kernel in big arrays, saved as ``BufferedUniform``.

``qlearn.rng.BufferedUniform`` hands out a Generator's ``random()`` numbers in order, drawing a
block of ``block`` numbers whenever it needs one and has none left. The numbers do not depend on
how they are split into draws, so the kernel can be handed many blocks at once
(``UniformFeed.refill``) and consume them at its own pace. What depends on the split is the
*saved* state: a ``BufferedUniform`` that has used ``n`` numbers has drawn exactly the blocks
needed for them, and keeps the rest of its last block as ``pending``. ``UniformFeed.state``
rebuilds that state (the generator as it was after those blocks, and those pending numbers),
so a learner saved from the kernel is the learner ``qlearn.train`` would have saved, and either
can continue it bit for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from qlearn.rng import BufferedUniform, generator_state


class UniformFeed:
    """The numbers of one ``BufferedUniform``, in an array the kernel reads from.

    ``buffer[pos:end]`` are the next numbers; the kernel returns its new ``pos`` through
    ``consumed``. Numbers of the stream are counted from the feed's start: the stream's
    pending numbers first, then block after block of the generator.

    Args:
        stream: The learner's stream (its generator is used from here on, not copied).
        capacity: Size of the buffer array (rounded up to hold at least two blocks).
    """

    def __init__(self, stream: BufferedUniform, capacity: int) -> None:
        pending = np.asarray(stream.pending(), dtype=float)
        self.rng, self.block = stream.rng, stream.block
        capacity = max(capacity, len(pending) + 2 * self.block)
        self.buffer = np.empty(capacity)
        self.buffer[: len(pending)] = pending
        self.pos, self.end = 0, len(pending)
        self.start = 0  # stream count of buffer[0]
        self.first = len(pending)  # stream count where the generator's first block begins
        self.blocks = 0  # blocks drawn from the generator so far
        self.states: dict[int, dict[str, Any]] = {}  # blocks drawn -> generator state then

    @property
    def used(self) -> int:
        """Numbers of the stream used so far."""
        return self.start + self.pos

    def available(self) -> int:
        return self.end - self.pos

    def consumed(self, pos: int) -> None:
        """The kernel has used the buffer up to ``pos``."""
        if not self.pos <= pos <= self.end:
            raise ValueError(f"consumed position {pos} outside {self.pos}..{self.end}")
        self.pos = pos

    def refill(self) -> None:
        """Drops the used numbers and fills the buffer with as many whole new blocks as fit."""
        left = self.end - self.pos
        self.buffer[:left] = self.buffer[self.pos : self.end]
        self.start, self.pos, self.end = self.used, 0, left
        while self.end + self.block <= len(self.buffer):
            self.states[self.blocks] = generator_state(self.rng)
            self.buffer[self.end : self.end + self.block] = self.rng.random(self.block)
            self.end += self.block
            self.blocks += 1
        needed = self._blocks_needed()
        for drawn in [b for b in self.states if b < needed]:
            del self.states[drawn]  # a saved state never needs these again

    def _blocks_needed(self) -> int:
        """Blocks a ``BufferedUniform`` would have drawn to hand out ``used`` numbers."""
        beyond = self.used - self.first
        return 0 if beyond <= 0 else -(-beyond // self.block)

    def state(self) -> dict[str, Any]:
        """``BufferedUniform.state()`` of the reference stream after ``used`` numbers."""
        blocks = self._blocks_needed()
        rng = self.states[blocks] if blocks < self.blocks else generator_state(self.rng)
        drawn = self.first + blocks * self.block  # stream count of the reference's draws
        pending = self.buffer[self.pos : drawn - self.start]
        return {**rng, "block": self.block, "pending": pending.tolist()}
