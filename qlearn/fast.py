"""The fast path of one Q-table: flat offsets, rows as Python lists, the update fused with act.

``QLearner``'s textbook methods index the numpy table with a state tuple. Per environment step
that costs a few microseconds of numpy overhead, more than the arithmetic. This module does the
same arithmetic, in the same order, on Python floats: a state's offset into the flat table is
computed once and cached, a row is read with one ``tolist()``, and ``step_update`` reads the
next state's row once for both the update's max and the next epsilon-greedy choice.

Every function here gives exactly the results of ``QLearner.update`` followed by
``QLearner.act`` (same table, same random draws, bit for bit); tests/qlearn/test_fast.py
checks it on seeded runs.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from qlearn.checks import finite_reward, finite_update, state_index
from qlearn.rng import BufferedUniform


class FlatTable:
    """A Q-table array seen as one flat vector, with each state's offset cached.

    Args:
        q: The table, C-contiguous float64, shape ``state_shape + (n_actions,)``; writes go
            through to it.
    """

    def __init__(self, q: np.ndarray) -> None:
        self.shape: tuple[int, ...] = q.shape[:-1]
        self.n_actions: int = q.shape[-1]
        self.flat = q.reshape(-1)  # a view, since q is contiguous
        self.strides = tuple(s // q.itemsize for s in q.strides[:-1])
        self.offsets: dict[Any, int] = {}

    def offset(self, state: Any) -> int:
        """Flat index of ``(state, action 0)``; StateError for an invalid state."""
        try:
            found = self.offsets.get(state)
        except TypeError:  # unhashable (a list or an array): check it, do not cache it
            return self._offset_of(state_index(state, self.shape))
        if found is None:
            found = self.offsets[state] = self._offset_of(state_index(state, self.shape))
        return found

    def _offset_of(self, index: tuple[int, ...]) -> int:
        return sum(i * stride for i, stride in zip(index, self.strides, strict=True))

    def row(self, offset: int) -> list[float]:
        """The Q-values at ``offset .. offset + n_actions`` as Python floats."""
        return self.flat[offset : offset + self.n_actions].tolist()


def choose(row: list[float], epsilon: float, uniforms: BufferedUniform) -> int:
    """Epsilon-greedy choice from one row, ties among maximal actions broken at random.

    Draws one number, plus one more when exploring or when several actions are maximal.
    """
    if uniforms.next() < epsilon:
        return uniforms.below(len(row))
    best = max(row)
    ties = row.count(best)
    if ties == 1:
        return row.index(best)
    tied = [a for a, value in enumerate(row) if value == best]
    return tied[uniforms.below(ties)]


def greedy(table: FlatTable, state: Any) -> int:
    """The lowest-index maximal action in ``state``, as ``np.argmax(q[state])``."""
    row = table.row(table.offset(state))
    return row.index(max(row))


def step_update(
    table: FlatTable,
    uniforms: BufferedUniform,
    params: tuple[float, float, float],
    transition: tuple[Any, int, Any, Any, bool, bool],
) -> int | None:
    """The Q-learning update on one transition, then the next epsilon-greedy action.

    Args:
        table: The learner's table.
        uniforms: The learner's random stream.
        params: ``(alpha, gamma, epsilon)``.
        transition: ``(state, action, reward, next_state, terminated, truncated)``; the action
            is already a valid int.

    Returns:
        The next action, or None when the episode ended (terminated or truncated).

    Raises:
        StateError, RewardError: A bad state, a non-finite reward, or a reward that would
            make the table non-finite (the table is then left unchanged).

    Implements: the study, Q-Learning eq. (1) (with alpha; Sutton & Barto 2018, eq. 6.8)
    followed by epsilon-greedy selection.
    """
    alpha, gamma, epsilon = params
    state, action, reward, next_state, terminated, truncated = transition
    i = table.offset(state) + action
    j = table.offset(next_state)
    row = table.row(j)
    if type(reward) is not float:
        reward = finite_reward(reward)
    target = reward + gamma * max(row) * (0.0 if terminated else 1.0)
    q_sa = float(table.flat[i])
    new = q_sa + alpha * (target - q_sa)
    if not math.isfinite(new):
        finite_reward(reward)
        finite_update(new, reward, (state_index(state, table.shape), action))
    table.flat[i] = new
    if terminated or truncated:
        return None
    if j + action == i:  # s' == s: the row just changed
        row[action] = new
    return choose(row, epsilon, uniforms)
