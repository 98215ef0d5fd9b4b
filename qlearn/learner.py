"""QLearner: a tabular Q-function with epsilon-greedy action selection and the Q-learning update.

The update (Watkins & Dayan 1992; Sutton & Barto 2018, sec. 6.5, eq. 6.8) is

    Q(s, a) <- Q(s, a) + alpha * (r + gamma * max_a' Q(s', a') * (1 - terminated) - Q(s, a))

The study's eq. (1), ``Q(s, a) = r + gamma * max_a' Q(s', a')``, is the case ``alpha = 1``: the
old value cancels and the entry is replaced by the target. With ``alpha < 1`` the entry moves a
fraction ``alpha`` of the way toward the target, which is what lets it average over stochastic
transitions. ``terminated`` (a true terminal state, e.g. a crash) drops the bootstrap term;
a truncated episode (a time limit) is not terminal, so the caller passes ``terminated=False``
and the update still bootstraps from ``s'``.

``act``, ``greedy``, ``values`` and ``update`` are written as the textbook says, on
``self.q[state]``. ``step_update`` (``update`` then ``act``, fused) is the fast path that
``train`` uses once per environment step; it lives in ``qlearn.fast`` and gives the same
results bit for bit. Uniform random numbers come from the learner's own stream
(``qlearn.rng.BufferedUniform``): the same seed gives the same actions, bit for bit.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from qlearn import checks, fast, storage
from qlearn.discretize import Discretizer
from qlearn.errors import QLearnError, StateError
from qlearn.rng import BufferedUniform, as_generator
from qlearn.schedules import Schedule

State = int | tuple[int, ...]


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
        uniforms: The learner's random stream; ``uniforms.state()`` is saved with the table.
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
        self.state_shape = checks.table_shape(state_shape)
        self.n_actions = checks.count("n_actions", n_actions)
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        if not math.isfinite(initial_value):
            raise QLearnError(f"initial_value must be finite, got {initial_value}")
        self.initial_value = float(initial_value)
        self.action_names = checks.action_names(action_names, self.n_actions)
        if discretizer is not None and discretizer.shape != self.state_shape:
            raise StateError(
                f"discretizer shape {discretizer.shape} != state_shape {self.state_shape}"
            )
        self.discretizer = discretizer
        self.metadata = dict(metadata or {})
        self.uniforms = BufferedUniform(as_generator(seed))
        self.epsilon_schedule: Schedule | None = None
        self.alpha_schedule: Schedule | None = None
        self.episodes_trained = 0
        self.updates = 0
        self.q = np.full(self.state_shape + (self.n_actions,), self.initial_value)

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
        self._fast = fast.FlatTable(table)

    @property
    def alpha(self) -> float:
        """Learning rate in [0, 1]."""
        return self._alpha

    @alpha.setter
    def alpha(self, value: float) -> None:
        self._alpha = checks.unit_interval("alpha", value)

    @property
    def gamma(self) -> float:
        """Discount factor in [0, 1]."""
        return self._gamma

    @gamma.setter
    def gamma(self, value: float) -> None:
        self._gamma = checks.unit_interval("gamma", value)

    @property
    def epsilon(self) -> float:
        """Exploration probability in [0, 1]."""
        return self._epsilon

    @epsilon.setter
    def epsilon(self, value: float) -> None:
        self._epsilon = checks.unit_interval("epsilon", value)

    @property
    def rng(self) -> np.random.Generator:
        """The generator behind ``uniforms``."""
        return self.uniforms.rng

    # --- the algorithm ----------------------------------------------------------------------

    def index(self, state: State) -> tuple[int, ...]:
        """``state`` as an index tuple into ``q`` (StateError if it is not a valid state)."""
        return checks.state_index(state, self.state_shape)

    def act(self, state: State) -> int:
        """An epsilon-greedy action in ``state``: with probability epsilon a uniformly random
        action, else a maximal one (a random one among ties).

        Implements: the study, Q-Learning "Exploration" (epsilon-greedy with decaying epsilon).
        """
        values = self.q[self.index(state)]
        if self.uniforms.next() < self.epsilon:
            return self.uniforms.below(self.n_actions)
        best = np.flatnonzero(values == values.max())
        if len(best) == 1:
            return int(best[0])
        return int(best[self.uniforms.below(len(best))])

    def greedy(self, state: State) -> int:
        """The lowest-index action with the largest Q-value in ``state`` (no randomness).

        That is ``int(np.argmax(self.q[state]))``, computed on the fast path
        (``qlearn.fast.greedy``) because evaluation calls it once per environment step.
        """
        return fast.greedy(self._fast, state)

    def values(self, state: State) -> np.ndarray:
        """A copy of the Q-values of ``state``, one per action."""
        return self.q[self.index(state)].copy()

    def update(
        self, state: State, action: int, reward: float, next_state: State, terminated: bool
    ) -> float:
        """Applies one Q-learning update and returns the TD error (target - old value).

        Raises:
            StateError, ActionError: A bad state or action.
            RewardError: A non-finite reward, or one that would make the table non-finite
                (the table is then left unchanged).

        Implements: the study, Q-Learning eq. (1) (the alpha = 1 case of this update);
        Sutton & Barto (2018), eq. 6.8.
        """
        s, a = self.index(state), checks.action_index(action, self.n_actions)
        s_next, reward = self.index(next_state), checks.finite_reward(reward)
        target = reward + self.gamma * self.q[s_next].max() * (1 - bool(terminated))
        td_error = target - self.q[s + (a,)]
        new_value = self.q[s + (a,)] + self.alpha * td_error
        self.q[s + (a,)] = checks.finite_update(new_value, reward, (s, a))
        self.updates += 1
        return float(td_error)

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

        The fast path (``qlearn.fast.step_update``): the same table and the same random draws
        as the two separate calls, bit for bit, while reading the next state's row once.

        Returns:
            The next action, or None when ``terminated`` or ``truncated``.

        Implements: the study, Q-Learning eq. (1) followed by epsilon-greedy selection.
        """
        a = checks.action_index(action, self.n_actions)
        transition = (state, a, reward, next_state, bool(terminated), bool(truncated))
        params = (self._alpha, self._gamma, self._epsilon)
        next_action = fast.step_update(self._fast, self.uniforms, params, transition)
        self.updates += 1
        return next_action

    def offset(self, state: State) -> int:
        """Flat index of ``(state, action 0)`` in ``q.reshape(-1)`` (cached per state)."""
        return self._fast.offset(state)

    # --- files ------------------------------------------------------------------------------

    def header(self) -> storage.LearnerHeader:
        """Everything but the table, as saved in the learner's file."""
        return storage.LearnerHeader(
            state_shape=self.state_shape,
            n_actions=self.n_actions,
            alpha=self.alpha,
            gamma=self.gamma,
            epsilon=self.epsilon,
            initial_value=self.initial_value,
            action_names=self.action_names,
            discretizer=self.discretizer,
            epsilon_schedule=self.epsilon_schedule,
            alpha_schedule=self.alpha_schedule,
            episodes_trained=self.episodes_trained,
            updates=self.updates,
            stream=self.uniforms.state(),
            metadata=self.metadata,
        )

    @classmethod
    def from_header(
        cls,
        q: np.ndarray,
        header: storage.LearnerHeader,
        seed: int | np.random.Generator | None = None,
    ) -> QLearner:
        """The learner a file describes; ``seed`` (when given) replaces its random state."""
        agent = cls(
            header.state_shape,
            header.n_actions,
            alpha=header.alpha,
            gamma=header.gamma,
            epsilon=header.epsilon,
            initial_value=header.initial_value,
            seed=seed,
            action_names=header.action_names,
            discretizer=header.discretizer,
            metadata=header.metadata,
        )
        agent.q = q
        if seed is None:
            agent.uniforms = BufferedUniform.from_state(header.stream)
        agent.epsilon_schedule = header.epsilon_schedule
        agent.alpha_schedule = header.alpha_schedule
        agent.episodes_trained = header.episodes_trained
        agent.updates = header.updates
        return agent

    def save(self, path: str | os.PathLike) -> None:
        """Writes the table and its header to ``path`` (.npz), atomically.

        The file holds the table, hyperparameters, action names, discretizer, schedules,
        training counters and the random stream's state, so ``load`` resumes bit for bit.
        """
        storage.write_learner(path, self.q, self.header())

    @classmethod
    def load(
        cls,
        path: str | os.PathLike,
        *,
        state_shape: Sequence[int] | None = None,
        n_actions: int | None = None,
        seed: int | np.random.Generator | None = None,
        max_bytes: int | None = None,
    ) -> QLearner:
        """Reads a learner written by ``save``.

        Args:
            path: The .npz file.
            state_shape: When given, the file's table must have this state shape.
            n_actions: When given, the file's table must have this many actions.
            seed: When given, replaces the saved random state.
            max_bytes: Largest decompressed size accepted (default ``storage.max_load_bytes()``).

        Raises:
            QTableFileError: A missing, corrupt, oversized or inconsistent file, or a table of
                another shape; the message names the file and the field.
        """
        q, header = storage.read_learner(
            path, state_shape=state_shape, n_actions=n_actions, max_bytes=max_bytes
        )
        return cls.from_header(q, header, seed)

    def __repr__(self) -> str:
        return (
            f"QLearner(state_shape={self.state_shape}, n_actions={self.n_actions}, "
            f"alpha={self.alpha}, gamma={self.gamma}, epsilon={self.epsilon})"
        )
