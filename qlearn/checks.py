"""Argument checks shared by the learners and the loops, each raising a named qlearn error.

Implements: the project's error convention (docs/CONTRACTS.md): every bad input gets an error
that names the thing and says what is wrong.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from typing import Any

import numpy as np

from qlearn.errors import ActionError, QLearnError, RewardError, StateError


def count(name: str, value: Any) -> int:
    """``value`` as an int >= 1."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise QLearnError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def unit_interval(name: str, value: Any) -> float:
    """``value`` as a float in [0, 1] (NaN is refused: it is in no interval)."""
    numeric = isinstance(value, (int, float, np.floating, np.integer))
    if isinstance(value, bool) or not numeric or not 0.0 <= value <= 1.0:
        raise QLearnError(f"{name} must be a number in [0, 1], got {value!r}")
    return float(value)


def table_shape(shape: int | Sequence[int]) -> tuple[int, ...]:
    """A state shape as a tuple of ints >= 1 (a plain int is a 1-D table)."""
    dims = (shape,) if isinstance(shape, (int, np.integer)) else tuple(shape)
    if not dims:
        raise StateError("state_shape must have at least one dimension")
    return tuple(count(f"state_shape[{j}]", n) for j, n in enumerate(dims))


def action_names(names: Sequence[str] | None, n_actions: int) -> list[str] | None:
    """The names as a list of strings, one per action (None stays None)."""
    if names is None:
        return None
    listed = [str(name) for name in names]
    if len(listed) != n_actions:
        raise ActionError(f"{len(listed)} action_names given for {n_actions} actions")
    return listed


def state_index(state: Any, shape: tuple[int, ...]) -> tuple[int, ...]:
    """``state`` (an int, a tuple or list of ints, an integer array) as an index tuple.

    Raises:
        StateError: Wrong number of components, a non-integer, or a component out of range.
    """
    if type(state) is tuple and len(state) == len(shape):  # the common case, checked quickly
        if all(type(i) is int and 0 <= i < n for i, n in zip(state, shape, strict=True)):
            return state
    key = state
    if isinstance(state, np.ndarray):
        state = tuple(state.tolist())
    elif isinstance(state, list):
        state = tuple(state)
    elif not isinstance(state, tuple):
        state = (state,)
    if len(state) != len(shape):
        raise StateError(
            f"state {key!r} has {len(state)} components, the table expects "
            f"{len(shape)} (state_shape {shape})"
        )
    for j, (i, n) in enumerate(zip(state, shape, strict=True)):
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
            raise StateError(f"state {key!r}: component {j} is {i!r}, not an integer")
        if not 0 <= i < n:
            raise StateError(f"state {key!r}: component {j} = {i} is outside 0..{n - 1}")
    return tuple(int(i) for i in state)


def action_index(action: Any, n_actions: int) -> int:
    """``action`` as an int in ``range(n_actions)``."""
    try:
        a = operator.index(action)
    except TypeError:
        raise ActionError(f"action {action!r} is not an integer") from None
    if not 0 <= a < n_actions:
        raise ActionError(f"action {a} is outside 0..{n_actions - 1}")
    return a


def finite_reward(reward: Any) -> float:
    """``reward`` as a float; NaN, infinities and non-numbers are refused."""
    numeric = isinstance(reward, (int, float, np.integer, np.floating))
    if isinstance(reward, (bool, np.bool_)) or not numeric:
        raise RewardError(f"reward must be a finite number, got {reward!r}")
    value = float(reward)
    if not math.isfinite(value):
        raise RewardError(f"reward must be a finite number, got {reward!r}")
    return value


def finite_update(new_value: float, reward: float, where: Any) -> float:
    """``new_value`` if it is finite; else the RewardError saying which reward overflowed.

    A finite reward can still overflow the table: with a reward of 1e308 the target
    ``r + gamma * max Q(s')`` exceeds the largest float64 once Q(s') is large.
    """
    if not math.isfinite(new_value):
        raise RewardError(
            f"reward {reward!r} would make Q[{where}] = {new_value} (not finite); "
            "rewards this large overflow float64: scale them down"
        )
    return new_value
