"""QLearner: a tabular Q-function with epsilon-greedy action selection and the Q-learning update.

The update (Watkins & Dayan 1992; Sutton & Barto 2018, sec. 6.5, eq. 6.8) is

    Q(s, a) <- Q(s, a) + alpha * (r + gamma * max_a' Q(s', a') * (1 - terminated) - Q(s, a))

The study's eq. (1), ``Q(s, a) = r + gamma * max_a' Q(s', a')``, is the case ``alpha = 1``: the
old value cancels and the entry is replaced by the target. With ``alpha < 1`` the entry moves a
fraction ``alpha`` of the way toward the target, which is what lets it average over stochastic
transitions. ``terminated`` (a true terminal state, e.g. a crash) drops the bootstrap term;
a truncated episode (a time limit) is not terminal, so the caller passes ``terminated=False``
and the update still bootstraps from ``s'``.

Speed: ``act`` and ``update`` run once per environment step, so they avoid per-call numpy
overhead. The table ``q`` is a numpy array, but the hot path works on its flat view with an
integer offset per state (cached in a dict after the state is first validated), reads a row with
one ``tolist()`` and does the arithmetic on Python floats. Uniform random numbers are drawn from
the learner's own Generator in blocks and consumed one at a time; the same seed gives the same
sequence of actions, bit for bit. ``step_update`` fuses ``update`` and the next ``act``.
"""

from __future__ import annotations

import math
import operator
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from qlearn.discretize import Discretizer
from qlearn.errors import ActionError, QLearnError, RewardError, StateError
from qlearn.schedules import Schedule

State = int | tuple[int, ...]
_BLOCK = 4096  # uniforms drawn from the Generator per refill


class QLearner:
    """A Q-table over ``state_shape`` x ``n_actions`` with epsilon-greedy control.

    A state is a tuple of indices into ``state_shape`` (for a 1-D table a plain int is also
    accepted). ``act`` is epsilon-greedy with ties among maximal actions broken uniformly at
    random; ``greedy`` is deterministic (the lowest-index maximal action).

    Args:
        state_shape: Number of values of each state component, e.g. ``(11,) * 5``.
        n_actions: Number of discrete actions.
        alpha: Learning rate in [0, 1].
        gamma: Discount factor in [0, 1].
        epsilon: Exploration probability in [0, 1].
        initial_value: Value every table entry starts from.
        seed: An int seed, a ``numpy.random.Generator`` (used, not copied), or None (fresh
            entropy).
        action_names: Optional names of the actions, saved with the table.
        discretizer: Optional Discretizer whose shape is ``state_shape``, saved with the table.
        metadata: Optional JSON-serialisable dict saved with the table (e.g. the track name).

    Attributes:
        epsilon_schedule, alpha_schedule: Schedules ``train`` uses when it is given none
            (set by ``train``, saved with the table); None means "keep the current value".
        episodes_trained: Episodes ``train`` has run with this learner (schedules continue
            from here when training resumes).
        updates: Number of ``update`` / ``step_update`` calls.

    Implements: the study, Q-Learning eq. (1) and Table I; Sutton & Barto (2018), sec. 6.5.
    """

    def __init__(
        self,
        state_shape: int | Sequence[int],
        n_actions: int,
        *,
        alpha: float,
        gamma: float,
        epsilon: float,
        initial_value: float = 0.0,
        seed: int | np.random.Generator | None = None,
        action_names: Sequence[str] | None = None,
        discretizer: Discretizer | None = None,
        metadata: dict[str, Any] | None = None,
    ) -> None:
        self.state_shape = _check_shape(state_shape)
        self.n_actions = _check_count("n_actions", n_actions)
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        if not math.isfinite(initial_value):
            raise QLearnError(f"initial_value must be finite, got {initial_value}")
        self.initial_value = float(initial_value)
        self.action_names = _check_names(action_names, self.n_actions)
        if discretizer is not None and discretizer.shape != self.state_shape:
            raise StateError(
                f"discretizer shape {discretizer.shape} != state_shape {self.state_shape}"
            )
        self.discretizer = discretizer
        self.metadata = dict(metadata or {})
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self._uniforms: list[float] = []
        self.epsilon_schedule: Schedule | None = None
        self.alpha_schedule: Schedule | None = None
        self.episodes_trained = 0
        self.updates = 0
        self.q = np.full(self.state_shape + (self.n_actions,), self.initial_value, dtype=float)

    # --- parameters -------------------------------------------------------------------------

    @property
    def q(self) -> np.ndarray:
        """The table, shape ``state_shape + (n_actions,)``; edit it in place or assign a new one."""
        return self._q

    @q.setter
    def q(self, table: np.ndarray) -> None:
        table = np.ascontiguousarray(table, dtype=float)
        expected = self.state_shape + (self.n_actions,)
        if table.shape != expected:
            raise StateError(f"Q-table has shape {table.shape}, expected {expected}")
        self._q = table
        self._flat = table.reshape(-1)  # a view: writes through it land in self._q
        self._offsets: dict[Any, int] = {}
        self._strides = tuple(s // table.itemsize for s in table.strides[:-1])

    alpha = property(lambda self: self._alpha, lambda self, v: self._set("alpha", v))
    gamma = property(lambda self: self._gamma, lambda self, v: self._set("gamma", v))
    epsilon = property(lambda self: self._epsilon, lambda self, v: self._set("epsilon", v))

    def _set(self, name: str, value: float) -> None:
        if not isinstance(value, (int, float, np.floating, np.integer)) or not 0.0 <= value <= 1:
            raise QLearnError(f"{name} must be a number in [0, 1], got {value!r}")
        setattr(self, "_" + name, float(value))

    # --- state and action checks ------------------------------------------------------------

    def offset(self, state: State) -> int:
        """Flat index of ``(state, action 0)`` in ``q.reshape(-1)``.

        Raises:
            StateError: ``state`` is not a valid index tuple (or int for a 1-D table).
        """
        try:
            offset = self._offsets.get(state)
        except TypeError:  # unhashable: a list or an array
            return self._checked_offset(state)
        return self._new_offset(state) if offset is None else offset

    def _new_offset(self, state: Any) -> int:
        """Offset of a state not seen before, cached; plain-int tuples take a quick check."""
        if type(state) is tuple and len(state) == len(self.state_shape):
            offset = 0
            for i, n, stride in zip(state, self.state_shape, self._strides, strict=True):
                if type(i) is not int or not 0 <= i < n:
                    break
                offset += i * stride
            else:
                self._offsets[state] = offset
                return offset
        offset = self._checked_offset(state)
        self._offsets[state] = offset
        return offset

    def _checked_offset(self, state: Any) -> int:
        """Offset of any state form (int, tuple, list, integer array), with named errors."""
        key = state
        if isinstance(state, np.ndarray):
            state = tuple(state.tolist())
        elif isinstance(state, list):
            state = tuple(state)
        elif not isinstance(state, tuple):
            state = (state,)
        if len(state) != len(self.state_shape):
            raise StateError(
                f"state {key!r} has {len(state)} components, the table expects "
                f"{len(self.state_shape)} (state_shape {self.state_shape})"
            )
        offset = 0
        dims = zip(state, self.state_shape, self._strides, strict=True)
        for j, (i, n, stride) in enumerate(dims):
            if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
                raise StateError(f"state {key!r}: component {j} is {i!r}, not an integer")
            if not 0 <= i < n:
                raise StateError(f"state {key!r}: component {j} = {i} is outside 0..{n - 1}")
            offset += int(i) * stride
        return offset

    def _action(self, action: int) -> int:
        try:
            a = operator.index(action)
        except TypeError:
            raise ActionError(f"action {action!r} is not an integer") from None
        if not 0 <= a < self.n_actions:
            raise ActionError(f"action {a} is outside 0..{self.n_actions - 1}")
        return a

    # --- acting -----------------------------------------------------------------------------

    def _uniform(self) -> float:
        """Next uniform [0, 1) number from the learner's Generator (drawn in blocks)."""
        if not self._uniforms:
            self._uniforms = self.rng.random(_BLOCK).tolist()[::-1]
        return self._uniforms.pop()

    def _choose(self, row: list[float]) -> int:
        """Epsilon-greedy choice from one row of Q-values, random among tied maxima."""
        n = self.n_actions
        if self._uniform() < self._epsilon:
            return min(int(self._uniform() * n), n - 1)
        best = max(row)
        ties = row.count(best)
        if ties == 1:
            return row.index(best)
        tied = [a for a, v in enumerate(row) if v == best]
        return tied[min(int(self._uniform() * ties), ties - 1)]

    def act(self, state: State) -> int:
        """An epsilon-greedy action in ``state``.

        Implements: the study, Q-Learning "Exploration" (epsilon-greedy with decaying epsilon).
        """
        i = self.offset(state)
        return self._choose(self._flat[i : i + self.n_actions].tolist())

    def greedy(self, state: State) -> int:
        """The lowest-index action with the largest Q-value in ``state`` (no randomness)."""
        i = self.offset(state)
        row = self._flat[i : i + self.n_actions].tolist()
        return row.index(max(row))

    def values(self, state: State) -> np.ndarray:
        """A copy of the Q-values of ``state``, one per action."""
        i = self.offset(state)
        return self._flat[i : i + self.n_actions].copy()

    # --- learning ---------------------------------------------------------------------------

    def update(
        self, state: State, action: int, reward: float, next_state: State, terminated: bool
    ) -> float:
        """Applies one Q-learning update and returns the TD error (target - old value).

        Raises:
            StateError, ActionError, RewardError: on a bad state, action or reward.

        Implements: the study, Q-Learning eq. (1) (the alpha = 1 case of this update).
        """
        i = self.offset(state) + self._action(action)
        j = self.offset(next_state)
        future = 0.0 if terminated else max(self._flat[j : j + self.n_actions].tolist())
        return self._apply(i, reward, future)

    def _apply(self, i: int, reward: float, future: float) -> float:
        """Q[i] <- Q[i] + alpha * (reward + gamma * future - Q[i]); returns the TD error."""
        try:
            finite = -math.inf < reward < math.inf  # False for NaN
        except TypeError:
            finite = False
        if not finite:
            raise RewardError(f"reward must be a finite number, got {reward!r}")
        q_sa = float(self._flat[i])
        td_error = reward + self._gamma * future - q_sa
        self._flat[i] = q_sa + self._alpha * td_error
        self.updates += 1
        return td_error

    def step_update(
        self,
        state: State,
        action: int,
        reward: float,
        next_state: State,
        terminated: bool,
        truncated: bool = False,
    ) -> int | None:
        """``update`` then, unless the episode ended, ``act(next_state)``, in one call.

        Gives exactly the result of the two separate calls (same table, same random draws)
        while reading the next state's row once.

        Returns:
            The next action, or None when ``terminated`` or ``truncated``.

        Implements: the study, Q-Learning eq. (1) followed by epsilon-greedy selection.
        """
        n = self.n_actions
        a = self._action(action)
        i = self.offset(state) + a
        j = self.offset(next_state)
        row = self._flat[j : j + n].tolist()
        self._apply(i, reward, 0.0 if terminated else max(row))
        if terminated or truncated:
            return None
        if j + a == i:  # s' == s: the row just changed
            row[a] = float(self._flat[i])
        return self._choose(row)

    # --- files ------------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> None:
        """Writes the table and its metadata to ``path`` (.npz), atomically.

        The file holds the table, shape, hyperparameters, action names, discretizer, schedules,
        training counters and the random generator's state, so ``load`` resumes bit for bit.
        """
        from qlearn.storage import save_learner

        save_learner(self, path)

    @classmethod
    def load(
        cls,
        path: str | os.PathLike,
        *,
        state_shape: Sequence[int] | None = None,
        n_actions: int | None = None,
        seed: int | np.random.Generator | None = None,
    ) -> QLearner:
        """Reads a learner written by ``save``.

        Args:
            path: The .npz file.
            state_shape, n_actions: When given, the file's table must have them.
            seed: When given, replaces the saved random state.

        Raises:
            QTableFileError: Missing or corrupt file, or a table of another shape.
        """
        from qlearn.storage import load_learner

        return load_learner(path, state_shape=state_shape, n_actions=n_actions, seed=seed)

    def __repr__(self) -> str:
        return (
            f"QLearner(state_shape={self.state_shape}, n_actions={self.n_actions}, "
            f"alpha={self.alpha}, gamma={self.gamma}, epsilon={self.epsilon})"
        )


def _check_count(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise QLearnError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def _check_shape(shape: int | Sequence[int]) -> tuple[int, ...]:
    dims = (shape,) if isinstance(shape, (int, np.integer)) else tuple(shape)
    if not dims:
        raise StateError("state_shape must have at least one dimension")
    return tuple(_check_count(f"state_shape[{j}]", n) for j, n in enumerate(dims))


def _check_names(names: Sequence[str] | None, n_actions: int) -> list[str] | None:
    if names is None:
        return None
    names = [str(name) for name in names]
    if len(names) != n_actions:
        raise ActionError(f"{len(names)} action_names given for {n_actions} actions")
    return names
