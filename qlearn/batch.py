"""BatchQLearner: K independent Q-learners whose tables live in one array, stepped together.

The K learners share a table shape and an action set; everything else is their own: the table
``q[k]``, alpha, gamma, epsilon and their schedules (followed per learner's own episode count),
the counters, and the random stream (``qlearn.rng.BufferedUniforms``). One call of ``act``,
``update`` or ``step_update`` serves all of them (or any subset, ``learners=``) with a fixed
number of numpy operations, so the cost per step hardly grows with K.

Learner k is the same learner as ``QLearner(..., seed=seeds[k])``, bit for bit: the same
arithmetic in the same order on float64, and the same random numbers consumed in the same
order and the same blocks. ``learner(k)`` returns it as a ``QLearner``; ``from_learners``
stacks QLearners into a batch; tests/qlearn/test_batch.py checks both directions.

Implements: the study, Q-Learning eq. (1) and Table I, for K seeds (or K hyperparameter
settings) at once; Sutton & Barto (2018), sec. 6.5.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any, NoReturn, TypeVar

import numpy as np

from qlearn import checks, storage
from qlearn.discretize import Discretizer
from qlearn.errors import ActionError, QLearnError, RewardError, StateError
from qlearn.learner import QLearner
from qlearn.rng import BufferedUniform, BufferedUniforms, as_generator
from qlearn.schedules import Schedule, schedule_at

Index = np.ndarray  # int64 learner indices, distinct
E = TypeVar("E", bound=QLearnError)


def _about(error: E, k: int) -> E:
    """``error`` with ``learner = k`` set, for the loop to name the learner's episode."""
    error.learner = k
    return error


class BatchQLearner:
    """K Q-tables of ``state_shape`` x ``n_actions``, with epsilon-greedy control, in one array.

    States are integer arrays of shape (n, len(state_shape)), one row per learner addressed
    (a 1-D table also takes shape (n,)); actions, rewards and flags are arrays of shape (n,).
    Every method takes ``learners``, the indices of the learners addressed (default: all K, in
    order).

    Args:
        state_shape: Number of values of each state component, e.g. ``(11,) * 5``.
        n_actions: Number of discrete actions.
        seeds: One seed (int, Generator used as is, or None) per learner; K = ``len(seeds)``.
        alpha: The learning rate, a number in [0, 1] for all learners, or one per learner.
        gamma: The discount, likewise.
        epsilon: The exploration rate, likewise.
        initial_value: Initial table value, for all learners or one per learner.
        action_names: Shared by all learners, saved with the tables.
        discretizer: Shared by all learners, saved with the tables.
        metadata: A JSON-ready dict for all learners (copied), or one per learner.

    Attributes:
        q: The tables, shape ``(K,) + state_shape + (n_actions,)``.
        uniforms: The K random streams.
        epsilon_schedules, alpha_schedules: Each learner's schedules (None: keep its value).
        episodes_trained, updates: Per-learner counters, int arrays (K,).

    Implements: the study, Q-Learning eq. (1), for K learners at once.
    """

    def __init__(
        self,
        state_shape: int | Sequence[int],
        n_actions: int,
        *,
        seeds: Sequence[int | np.random.Generator | None],
        alpha: float | Sequence[float],
        gamma: float | Sequence[float],
        epsilon: float | Sequence[float],
        initial_value: float | Sequence[float] = 0.0,
        action_names: Sequence[str] | None = None,
        discretizer: Discretizer | None = None,
        metadata: dict[str, Any] | Sequence[dict[str, Any]] | None = None,
    ) -> None:
        self.state_shape = checks.table_shape(state_shape)
        self.n_actions = checks.count("n_actions", n_actions)
        self.n_learners = checks.count("len(seeds)", len(seeds))
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.initial_value = self._per_learner("initial_value", initial_value, _finite)
        self.action_names = checks.action_names(action_names, self.n_actions)
        if discretizer is not None and discretizer.shape != self.state_shape:
            raise StateError(
                f"discretizer shape {discretizer.shape} != state_shape {self.state_shape}"
            )
        self.discretizer = discretizer
        if metadata is None or isinstance(metadata, dict):
            self.metadata = [dict(metadata or {}) for _ in range(self.n_learners)]
        else:
            self.metadata = [dict(m) for m in self._listed("metadata", metadata)]
        self.uniforms = BufferedUniforms([as_generator(s) for s in seeds])
        self.epsilon_schedules: list[Schedule | None] = [None] * self.n_learners
        self.alpha_schedules: list[Schedule | None] = [None] * self.n_learners
        self.episodes_trained = np.zeros(self.n_learners, dtype=np.int64)
        self.updates = np.zeros(self.n_learners, dtype=np.int64)
        table = np.empty((self.n_learners,) + self.state_shape + (self.n_actions,))
        table[...] = self.initial_value.reshape((-1,) + (1,) * (table.ndim - 1))
        self.q = table

    # --- parameters -------------------------------------------------------------------------

    def _listed(self, name: str, values: Sequence[Any]) -> list[Any]:
        if len(values) != self.n_learners:
            raise QLearnError(f"{name} has {len(values)} entries for {self.n_learners} learners")
        return list(values)

    def _per_learner(self, name: str, value: Any, check: Any) -> np.ndarray:
        """A float array (K,) from one value or one per learner, each passed through check."""
        if isinstance(value, (int, float, np.integer, np.floating)):
            value = [value] * self.n_learners
        listed = self._listed(name, list(value))
        return np.array([check(f"{name}[{k}]", v) for k, v in enumerate(listed)], dtype=float)

    @property
    def q(self) -> np.ndarray:
        """The tables, shape ``(K,) + state_shape + (n_actions,)``; learner k's is ``q[k]``."""
        return self._q

    @q.setter
    def q(self, tables: np.ndarray) -> None:
        tables = np.ascontiguousarray(tables, dtype=float)
        expected = (self.n_learners,) + self.state_shape + (self.n_actions,)
        if tables.shape != expected:
            raise StateError(f"Q-tables have shape {tables.shape}, expected {expected}")
        self._q = tables
        n_states = math.prod(self.state_shape)
        self._rows = tables.reshape(self.n_learners * n_states, self.n_actions)  # a view
        self._first_row = np.arange(self.n_learners, dtype=np.int64) * n_states
        self._state_strides = np.array(
            [math.prod(self.state_shape[j + 1 :]) for j in range(len(self.state_shape))]
        )
        self._shape_bound = np.array(self.state_shape, dtype=np.uint64)

    @property
    def alpha(self) -> np.ndarray:
        """Each learner's learning rate, shape (K,) (read-only; assign to change)."""
        return _read_only(self._alpha)

    @alpha.setter
    def alpha(self, value: float | Sequence[float]) -> None:
        self._alpha = self._per_learner("alpha", value, checks.unit_interval)

    @property
    def gamma(self) -> np.ndarray:
        """Each learner's discount factor, shape (K,) (read-only; assign to change)."""
        return _read_only(self._gamma)

    @gamma.setter
    def gamma(self, value: float | Sequence[float]) -> None:
        self._gamma = self._per_learner("gamma", value, checks.unit_interval)

    @property
    def epsilon(self) -> np.ndarray:
        """Each learner's exploration probability, shape (K,) (read-only; assign to change)."""
        return _read_only(self._epsilon)

    @epsilon.setter
    def epsilon(self, value: float | Sequence[float]) -> None:
        self._epsilon = self._per_learner("epsilon", value, checks.unit_interval)

    def start_episodes(self, learners: Sequence[int] | np.ndarray) -> None:
        """Sets epsilon and alpha of ``learners`` from their schedules at their episode counts
        (or step counts, ``updates``, for a schedule that runs by environment steps).

        Implements: the study, Table I (epsilon and alpha decay per episode), per learner.
        """
        for k in np.asarray(learners, dtype=np.int64).tolist():
            episode, steps = int(self.episodes_trained[k]), int(self.updates[k])
            eps, alpha = self.epsilon_schedules[k], self.alpha_schedules[k]
            if eps is not None:
                value = schedule_at(eps, episode, steps)
                self._epsilon[k] = checks.unit_interval(f"epsilon[{k}]", value)
            if alpha is not None:
                value = schedule_at(alpha, episode, steps)
                self._alpha[k] = checks.unit_interval(f"alpha[{k}]", value)

    def settings(self, k: int) -> dict[str, Any]:
        """Learner k's settings, as ``qlearn.history.run_meta`` records them."""
        return {
            "state_shape": self.state_shape,
            "n_actions": self.n_actions,
            "gamma": float(self._gamma[k]),
            "alpha": float(self._alpha[k]),
            "epsilon": float(self._epsilon[k]),
            "initial_value": float(self.initial_value[k]),
            "episodes_trained": int(self.episodes_trained[k]),
        }

    # --- indices and checks -----------------------------------------------------------------
    # ``learners`` is None (all K, in order: the fast path, no gathers) or distinct indices.

    def _learners(self, learners: Sequence[int] | np.ndarray | None) -> Index | None:
        if learners is None:
            return None
        idx = np.asarray(learners, dtype=np.int64).reshape(-1)
        if idx.size and (
            idx.min() < 0 or idx.max() >= self.n_learners or np.bincount(idx).max() > 1
        ):
            raise QLearnError(f"learners must be distinct indices in 0..{self.n_learners - 1}")
        return idx

    def _count(self, learners: Index | None) -> int:
        return self.n_learners if learners is None else len(learners)

    def _of(self, values: np.ndarray, learners: Index | None) -> np.ndarray:
        """The per-learner ``values`` (K,) of the learners addressed."""
        return values if learners is None else values[learners]

    def rows(self, states: np.ndarray, learners: Index | None = None) -> np.ndarray:
        """Row numbers in ``q.reshape(-1, n_actions)`` of each learner's state.

        Raises:
            StateError: A state of the wrong shape, not integer, or out of range (the message
                names the learner and the component).
        """
        states = np.asarray(states)
        if states.ndim == 1 and len(self.state_shape) == 1:
            states = states[:, None]
        n = self._count(learners)
        if states.shape != (n, len(self.state_shape)) or states.dtype.kind not in "iu":
            self._explain(states, learners)
        if states.dtype != np.int64:
            states = states.astype(np.int64)
        # as unsigned, a negative component is huge: one comparison checks both bounds
        if (states.view(np.uint64) >= self._shape_bound).any():
            self._explain(states, learners)
        return self._of(self._first_row, learners) + states @ self._state_strides

    def _explain(self, states: np.ndarray, learners: Index | None) -> NoReturn:
        """Raises the StateError that says what is wrong with ``states``."""
        idx = np.arange(self.n_learners) if learners is None else learners
        if states.ndim != 2 or len(states) != len(idx):
            raise StateError(
                f"states have shape {states.shape}, expected ({len(idx)}, "
                f"{len(self.state_shape)}): one row per learner"
            )
        for k, row in zip(idx.tolist(), states, strict=True):
            try:
                checks.state_index(tuple(row.tolist()), self.state_shape)
            except StateError as exc:
                raise _about(StateError(f"learner {k}: {exc}"), k) from None
        raise StateError(f"states of dtype {states.dtype} are not integer arrays")

    def _actions(self, actions: Any, learners: Index | None) -> np.ndarray:
        a = np.asarray(actions)
        n = self._count(learners)
        if a.shape != (n,) or a.dtype.kind not in "iu":
            raise ActionError(f"actions must be an integer array of shape ({n},)")
        if a.dtype != np.int64:
            a = a.astype(np.int64)
        if (a.view(np.uint64) >= self.n_actions).any():  # negative actions included
            i = int(np.flatnonzero((a < 0) | (a >= self.n_actions))[0])
            k = i if learners is None else int(learners[i])
            message = f"learner {k}: action {a[i]} is outside 0..{self.n_actions - 1}"
            raise _about(ActionError(message), k)
        return a

    def _rewards(self, rewards: Any, learners: Index | None) -> np.ndarray:
        try:
            r = np.asarray(rewards, dtype=float)
        except (TypeError, ValueError):
            raise RewardError(f"rewards {rewards!r} are not numbers") from None
        if r.shape != (self._count(learners),):
            raise RewardError(f"rewards have shape {r.shape}, expected ({self._count(learners)},)")
        return r

    # --- the algorithm, for many learners at once -------------------------------------------

    def _choose(self, values: np.ndarray, learners: Index | None) -> np.ndarray:
        """Epsilon-greedy choice from one row per learner, as ``qlearn.fast.choose`` per row.

        Each learner draws one number, plus one more when exploring or when several of its
        actions are maximal. That second number picks among the candidates (every action when
        exploring, else the maximal ones) as ``BufferedUniform.below`` does: the candidate
        of rank ``min(int(u * n), n - 1)`` in index order.
        """
        explore = self.uniforms.take(learners) < self._of(self._epsilon, learners)
        candidates = (values == values.max(axis=1, keepdims=True)) | explore[:, None]
        n = candidates.sum(axis=1)
        actions = candidates.argmax(axis=1)  # the only candidate, where there is one
        second = explore | (n > 1)
        j: slice | np.ndarray
        streams: Index | None
        if second.all():
            j, streams = slice(None), learners
        elif second.any():
            j = np.flatnonzero(second)
            streams = j if learners is None else learners[j]
        else:
            return actions
        n = n[j]
        rank = np.minimum((self.uniforms.take(streams) * n).astype(np.int64), n - 1)
        actions[j] = (np.cumsum(candidates[j], axis=1) > rank[:, None]).argmax(axis=1)
        return actions

    def act(
        self, states: np.ndarray, learners: Sequence[int] | np.ndarray | None = None
    ) -> np.ndarray:
        """An epsilon-greedy action per learner, shape (n,).

        Implements: the study, Q-Learning "Exploration" (epsilon-greedy), per learner.
        """
        idx = self._learners(learners)
        return self._choose(self._rows[self.rows(states, idx)], idx)

    def greedy(
        self, states: np.ndarray, learners: Sequence[int] | np.ndarray | None = None
    ) -> np.ndarray:
        """Each learner's lowest-index maximal action, shape (n,) (no randomness)."""
        idx = self._learners(learners)
        return self._rows[self.rows(states, idx)].argmax(axis=1)

    def values(
        self, states: np.ndarray, learners: Sequence[int] | np.ndarray | None = None
    ) -> np.ndarray:
        """A copy of each learner's Q-values in its state, shape (n, n_actions)."""
        idx = self._learners(learners)
        return self._rows[self.rows(states, idx)]

    def _apply(
        self,
        rows: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        future: np.ndarray,
        terminated: np.ndarray,
        learners: Index | None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Q <- Q + alpha (r + gamma max Q(s') (1 - terminated) - Q) per learner.

        Returns:
            The new values and the TD errors (target - old value).

        Refuses (leaving every table unchanged) a non-finite reward or a non-finite result.
        """
        target = rewards + self._of(self._gamma, learners) * future * ~terminated
        q_sa = self._rows[rows, actions]
        td_error = target - q_sa
        new = q_sa + self._of(self._alpha, learners) * td_error
        if not np.isfinite(new).all():
            self._refuse(new, rewards, rows, actions, learners)
        self._rows[rows, actions] = new
        if learners is None:
            self.updates += 1
        else:
            self.updates[learners] += 1
        return new, td_error

    def _refuse(
        self,
        new: np.ndarray,
        rewards: np.ndarray,
        rows: np.ndarray,
        actions: np.ndarray,
        learners: Index | None,
    ) -> NoReturn:
        """Raises the RewardError for the first learner whose update is not finite."""
        i = int(np.flatnonzero(~np.isfinite(new))[0])
        k = i if learners is None else int(learners[i])
        state = np.unravel_index(rows[i] - self._first_row[k], self.state_shape)
        where = (tuple(int(c) for c in state), int(actions[i]))
        try:
            checks.finite_reward(float(rewards[i]))
            checks.finite_update(float(new[i]), float(rewards[i]), where)
        except RewardError as exc:
            raise _about(RewardError(f"learner {k}: {exc}"), k) from None
        raise AssertionError("unreachable: a non-finite update has a reason")

    def update(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_states: np.ndarray,
        terminated: np.ndarray,
        learners: Sequence[int] | np.ndarray | None = None,
    ) -> np.ndarray:
        """One Q-learning update per learner; returns the TD errors (target - old value).

        Implements: the study, Q-Learning eq. (1) (alpha = 1), per learner.
        """
        idx = self._learners(learners)
        rows = self.rows(states, idx)
        a = self._actions(actions, idx)
        future = self._rows[self.rows(next_states, idx)].max(axis=1)
        term = np.asarray(terminated, dtype=bool)
        return self._apply(rows, a, self._rewards(rewards, idx), future, term, idx)[1]

    def step_update(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_states: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
        learners: Sequence[int] | np.ndarray | None = None,
    ) -> np.ndarray:
        """``update`` then, for each learner whose episode goes on, ``act(next_state)``.

        Returns:
            The next action per learner, shape (n,), -1 where the episode ended.

        Implements: the study, Q-Learning eq. (1) followed by epsilon-greedy selection.
        """
        idx = self._learners(learners)
        rows, next_rows = self.rows(states, idx), self.rows(next_states, idx)
        a = self._actions(actions, idx)
        next_values = self._rows[next_rows]
        term = np.asarray(terminated, dtype=bool)
        reward = self._rewards(rewards, idx)
        new = self._apply(rows, a, reward, next_values.max(axis=1), term, idx)[0]
        same = np.flatnonzero(next_rows == rows)  # s' == s: that row just changed
        if same.size:
            next_values[same, a[same]] = new[same]
        going = ~(term | np.asarray(truncated, dtype=bool))
        if going.all():
            return self._choose(next_values, idx)
        out = np.full(self._count(idx), -1, dtype=np.int64)
        if going.any():
            g = np.flatnonzero(going)
            out[g] = self._choose(next_values[g], g if idx is None else idx[g])
        return out

    # --- single learners and files ----------------------------------------------------------

    def header(self, k: int) -> storage.LearnerHeader:
        """Learner k's header, as a ``QLearner`` file holds it."""
        return storage.LearnerHeader(
            state_shape=self.state_shape,
            n_actions=self.n_actions,
            alpha=float(self._alpha[k]),
            gamma=float(self._gamma[k]),
            epsilon=float(self._epsilon[k]),
            initial_value=float(self.initial_value[k]),
            action_names=self.action_names,
            discretizer=self.discretizer,
            epsilon_schedule=self.epsilon_schedules[k],
            alpha_schedule=self.alpha_schedules[k],
            episodes_trained=int(self.episodes_trained[k]),
            updates=int(self.updates[k]),
            stream=self.uniforms.state(k),
            metadata=self.metadata[k],
        )

    def learner(self, k: int) -> QLearner:
        """Learner k as an independent ``QLearner`` (its table, stream and counters copied)."""
        if not 0 <= k < self.n_learners:
            raise QLearnError(f"learner {k} is outside 0..{self.n_learners - 1}")
        return QLearner.from_header(self._q[k].copy(), self.header(k))

    @classmethod
    def from_headers(cls, q: np.ndarray, headers: Sequence[storage.LearnerHeader]) -> BatchQLearner:
        """The batch whose learner k has table ``q[k]`` and header ``headers[k]``.

        Raises:
            QLearnError: The learners differ in table shape, action names or discretizer.
        """
        first = headers[0]
        for k, h in enumerate(headers):
            shared = (h.state_shape, h.n_actions, h.action_names, h.discretizer)
            if shared != (
                first.state_shape,
                first.n_actions,
                first.action_names,
                first.discretizer,
            ):
                raise QLearnError(
                    f"learner {k} differs from learner 0 in table shape, action names or "
                    "discretizer; a batch shares them"
                )
        batch = cls(
            first.state_shape,
            first.n_actions,
            seeds=[None] * len(headers),
            alpha=[h.alpha for h in headers],
            gamma=[h.gamma for h in headers],
            epsilon=[h.epsilon for h in headers],
            initial_value=[h.initial_value for h in headers],
            action_names=first.action_names,
            discretizer=first.discretizer,
            metadata=[h.metadata for h in headers],
        )
        batch.q = q
        batch.uniforms = BufferedUniforms.from_streams(
            [BufferedUniform.from_state(h.stream) for h in headers]
        )
        batch.epsilon_schedules = [h.epsilon_schedule for h in headers]
        batch.alpha_schedules = [h.alpha_schedule for h in headers]
        batch.episodes_trained[:] = [h.episodes_trained for h in headers]
        batch.updates[:] = [h.updates for h in headers]
        return batch

    @classmethod
    def from_learners(cls, learners: Sequence[QLearner]) -> BatchQLearner:
        """A batch continuing copies of ``learners`` (tables, streams, schedules, counters)."""
        if not learners:
            raise QLearnError("from_learners needs at least one learner")
        return cls.from_headers(np.stack([a.q for a in learners]), [a.header() for a in learners])

    def save(self, path: str | os.PathLike) -> None:
        """Writes every table and header to one .npz file, atomically (``qlearn.storage``).

        Each learner can also be saved alone in the ``QLearner`` format: ``learner(k).save``.
        """
        storage.write_batch(path, self._q, [self.header(k) for k in range(self.n_learners)])

    @classmethod
    def load(cls, path: str | os.PathLike, *, max_bytes: int | None = None) -> BatchQLearner:
        """Reads a batch written by ``save``.

        Raises:
            QTableFileError: A missing, corrupt, oversized or inconsistent file (the message
                names the file and the field).
        """
        return cls.from_headers(*storage.read_batch(path, max_bytes=max_bytes))

    def __repr__(self) -> str:
        return (
            f"BatchQLearner(n_learners={self.n_learners}, state_shape={self.state_shape}, "
            f"n_actions={self.n_actions})"
        )


def _finite(name: str, value: Any) -> float:
    if not math.isfinite(value):
        raise QLearnError(f"{name} must be finite, got {value}")
    return float(value)


def _read_only(values: np.ndarray) -> np.ndarray:
    view = values.view()
    view.flags.writeable = False
    return view
