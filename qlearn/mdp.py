"""Small tabular MDPs with known answers: a chain, a cliff gridworld and a random stochastic MDP.

Each is a ``TabularMDP`` (transition probabilities ``P[s, a, s']``, rewards ``R[s, a, s']``,
terminal states and a start distribution). ``value_iteration`` computes its optimal Q* exactly
(to round-off), and ``TabularEnv`` runs it behind the Gymnasium reset/step API, so ``train`` can
learn it and a test can compare the learned table with Q*. The observation is the state index.

Implements: Bellman (1957) optimality equation solved by value iteration (Sutton & Barto 2018,
sec. 4.4); the cliff walk of Sutton & Barto (2018), example 6.6.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from qlearn.errors import ActionError, QLearnError
from qlearn.rng import BufferedUniform, BufferedUniforms

ENV_BLOCK = 1024  # uniforms an env's stream draws per refill

# Gridworld actions, in this order.
UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
GRID_ACTIONS = ("up", "right", "down", "left")


@dataclass(frozen=True)
class TabularMDP:
    """A finite MDP.

    Attributes:
        P: Transition probabilities, shape (S, A, S); each ``P[s, a]`` sums to 1.
        R: Reward of each transition, shape (S, A, S).
        terminal: Boolean (S,); an episode ends on entering a terminal state.
        start: Start-state distribution, shape (S,).
        action_names: One name per action.
        shape: For gridworlds (rows, cols) with state = row * cols + col; else None.
    """

    P: np.ndarray
    R: np.ndarray
    terminal: np.ndarray
    start: np.ndarray
    action_names: tuple[str, ...]
    shape: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        n_states, n_actions, n_next = self.P.shape
        if n_next != n_states or self.R.shape != self.P.shape:
            raise QLearnError(f"P {self.P.shape} and R {self.R.shape} must both be (S, A, S)")
        if not np.allclose(self.P.sum(axis=2), 1.0) or (self.P < 0).any():
            bad = np.argwhere(~np.isclose(self.P.sum(axis=2), 1.0) | (self.P < 0).any(axis=2))
            s, a = bad[0].tolist()
            raise QLearnError(
                f"each P[s, a] must be a probability distribution over s'; P[{s}, {a}] is not"
            )
        if self.terminal.shape != (n_states,) or self.start.shape != (n_states,):
            raise QLearnError(
                f"terminal {self.terminal.shape} and start {self.start.shape} must both have "
                f"shape (S,) = ({n_states},)"
            )
        if not np.isclose(self.start.sum(), 1.0) or self.start[self.terminal].any():
            raise QLearnError("start must be a distribution over non-terminal states")
        if len(self.action_names) != n_actions:
            raise QLearnError(f"{len(self.action_names)} action names for {n_actions} actions")

    @property
    def n_states(self) -> int:
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        return self.P.shape[1]


def value_iteration(
    mdp: TabularMDP, gamma: float, tol: float = 1e-12, max_iter: int = 100_000
) -> np.ndarray:
    """Optimal action values Q*, shape (S, A); terminal states' rows are 0.

    Iterates ``Q(s,a) = sum_s' P[s,a,s'] (R[s,a,s'] + gamma (1 - terminal[s']) max_a' Q(s',a'))``
    until the largest change is below ``tol``.

    Raises:
        QLearnError: No convergence within ``max_iter`` sweeps (e.g. gamma = 1 with a cycle).

    Implements: Sutton & Barto (2018), sec. 4.4 (value iteration), on action values.
    """
    q = np.zeros((mdp.n_states, mdp.n_actions))
    live = ~mdp.terminal
    for _ in range(max_iter):
        v = np.where(live, q.max(axis=1), 0.0)
        new = (mdp.P * (mdp.R + gamma * v[None, None, :])).sum(axis=2)
        new[mdp.terminal] = 0.0
        if np.abs(new - q).max() < tol:
            return new
        q = new
    raise QLearnError(f"value iteration did not converge in {max_iter} sweeps (gamma={gamma})")


def reachable(mdp: TabularMDP) -> np.ndarray:
    """Boolean (S,): states reachable from the start distribution (terminal ones included)."""
    seen = mdp.start > 0
    frontier = seen.copy()
    while frontier.any():
        live = frontier & ~mdp.terminal
        nxt = (mdp.P[live] > 0).any(axis=(0, 1))
        frontier = nxt & ~seen
        seen |= nxt
    return seen


def chain(n: int = 6) -> TabularMDP:
    """States 0..n-1 in a row, start at 0; "right" moves one step right, "left" one step left
    (staying at 0); entering state n-1 (terminal) pays +1, every other step pays 0.

    With discount gamma, Q*(s, right) = gamma ** (n - 2 - s) and Q*(s, left) = gamma * V*(s-1)
    (V*(0) = Q*(0, right) for s = 0).
    """
    if n < 2:
        raise QLearnError(f"a chain needs n >= 2 states, got {n}")
    P = np.zeros((n, 2, n))
    R = np.zeros((n, 2, n))
    for s in range(n):
        P[s, 0, max(s - 1, 0)] = 1.0
        P[s, 1, min(s + 1, n - 1)] = 1.0
    R[:, :, n - 1] = 1.0
    R[n - 1] = 0.0
    terminal = np.zeros(n, dtype=bool)
    terminal[n - 1] = True
    start = np.zeros(n)
    start[0] = 1.0
    return TabularMDP(P, R, terminal, start, ("left", "right"))


def cliff_gridworld(rows: int = 4, cols: int = 12) -> TabularMDP:
    """Sutton & Barto's cliff walk: start at the bottom-left, goal (terminal) at the bottom-right,
    the bottom cells between them a cliff. Each move pays -1; stepping into the cliff pays -100
    and returns the agent to the start. Moves into the outer wall leave the agent in place.

    The optimal return from the start is -(cols + 1) (up, right along the edge, down).

    Implements: Sutton & Barto (2018), example 6.6 (Cliff Walking).
    """
    if rows < 2 or cols < 3:
        raise QLearnError(f"cliff gridworld needs rows >= 2 and cols >= 3, got {rows}x{cols}")
    n = rows * cols
    start_s, goal_s = (rows - 1) * cols, rows * cols - 1
    cliff = set(range(start_s + 1, goal_s))
    P = np.zeros((n, 4, n))
    R = np.full((n, 4, n), -1.0)
    moves = {UP: (-1, 0), RIGHT: (0, 1), DOWN: (1, 0), LEFT: (0, -1)}
    for s in range(n):
        r, c = divmod(s, cols)
        for a, (dr, dc) in moves.items():
            nr, nc = min(max(r + dr, 0), rows - 1), min(max(c + dc, 0), cols - 1)
            nxt = nr * cols + nc
            if nxt in cliff:
                P[s, a, start_s] = 1.0
                R[s, a, start_s] = -100.0
            else:
                P[s, a, nxt] = 1.0
    terminal = np.zeros(n, dtype=bool)
    terminal[goal_s] = True
    start = np.zeros(n)
    start[start_s] = 1.0
    return TabularMDP(P, R, terminal, start, GRID_ACTIONS, shape=(rows, cols))


def random_mdp(
    n_states: int = 6, n_actions: int = 3, branching: int = 3, seed: int = 0
) -> TabularMDP:
    """A random MDP with stochastic transitions and no terminal state.

    Each (s, a) moves to ``branching`` distinct random successors with Dirichlet(1) weights;
    rewards ``R[s, a, s']`` are uniform in [0, 1); episodes start in a uniformly random state.
    """
    if not 1 <= branching <= n_states:
        raise QLearnError(f"branching must be in 1..{n_states}, got {branching}")
    rng = np.random.default_rng(seed)
    P = np.zeros((n_states, n_actions, n_states))
    for s in range(n_states):
        for a in range(n_actions):
            successors = rng.choice(n_states, size=branching, replace=False)
            P[s, a, successors] = rng.dirichlet(np.ones(branching))
    R = rng.random((n_states, n_actions, n_states))
    terminal = np.zeros(n_states, dtype=bool)
    start = np.full(n_states, 1.0 / n_states)
    return TabularMDP(P, R, terminal, start, tuple(f"a{k}" for k in range(n_actions)))


class TabularEnv:
    """Runs a TabularMDP behind the Gymnasium API (without depending on Gymnasium).

    ``reset(seed=None, options=None) -> (state, info)`` and ``step(action) -> (state, reward,
    terminated, truncated, info)``; the observation is the int state index. ``np_random`` is the
    env's own Generator, re-created when ``reset`` gets a seed. ``truncated`` becomes True after
    ``max_steps`` steps (None: never).

    Args:
        mdp: The MDP to run.
        max_steps: Time limit per episode, or None.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, mdp: TabularMDP, max_steps: int | None = None) -> None:
        self.mdp = mdp
        self.max_steps = max_steps
        self.n_states, self.n_actions = mdp.n_states, mdp.n_actions
        self._cum = np.cumsum(mdp.P, axis=2).tolist()  # cumulative P[s, a, :], for bisect
        self._start_cum = np.cumsum(mdp.start).tolist()
        self._rewards = mdp.R.tolist()
        self._terminal = mdp.terminal.tolist()
        self.np_random = np.random.default_rng()
        self._uniforms = BufferedUniform(self.np_random, ENV_BLOCK)
        self.state: int | None = None
        self._t = 0

    def _sample(self, cum: list[float]) -> int:
        """Inverse-CDF sampling: the first index whose cumulative probability exceeds u."""
        return min(bisect.bisect_right(cum, self._uniforms.next() * cum[-1]), len(cum) - 1)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[int, dict]:
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
            self._uniforms = BufferedUniform(self.np_random, ENV_BLOCK)
        self.state = self._sample(self._start_cum)
        self._t = 0
        return self.state, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict]:
        if self.state is None:
            raise QLearnError("call reset() before step()")
        if not 0 <= action < self.n_actions:
            raise ActionError(f"action {action} is outside 0..{self.n_actions - 1}")
        s = self.state
        nxt = self._sample(self._cum[s][action])
        self.state = nxt
        self._t += 1
        terminated = self._terminal[nxt]
        truncated = self.max_steps is not None and self._t >= self.max_steps and not terminated
        return nxt, self._rewards[s][action][nxt], terminated, truncated, {}


SAME_STEP = "SameStep"
"""Gymnasium's ``AutoresetMode.SAME_STEP.value``: an ended env is reset inside ``step``."""


class TabularVectorEnv:
    """``num_envs`` copies of ``TabularEnv`` stepped together, with same-step autoreset.

    The Gymnasium 1.x vector API without Gymnasium: ``reset(seed=None, options=None) -> (obs,
    info)`` and ``step(actions) -> (obs, rewards, terminated, truncated, info)``, observations
    an int array (num_envs,). When env i's episode ends in a step, ``obs[i]`` is already the
    first state of its next episode, ``info["final_obs"][i]`` the state the episode ended in,
    and ``info["_final_obs"]`` (and ``"_final_info"``) mark the ended envs, as Gymnasium's
    ``AutoresetMode.SAME_STEP``.

    Env i is ``TabularEnv`` with its own generator and exactly its random draws: seeded the
    same, it gives the same episodes, bit for bit. ``reset(seed=s)`` seeds env i with
    ``s + i`` (Gymnasium's convention) or with ``s[i]`` for a list;
    ``reset(options={"reset_mask": mask})`` resets only the masked envs.

    Args:
        mdp: The MDP every env runs.
        num_envs: Number of envs.
        max_steps: Time limit per episode, or None.
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": SAME_STEP}

    def __init__(self, mdp: TabularMDP, num_envs: int, max_steps: int | None = None) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise QLearnError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.mdp, self.num_envs, self.max_steps = mdp, num_envs, max_steps
        self._cum = np.cumsum(mdp.P, axis=2)
        self._start_cum = np.cumsum(mdp.start)
        self._uniforms = BufferedUniforms(
            [np.random.default_rng() for _ in range(num_envs)], ENV_BLOCK
        )
        self.state: np.ndarray | None = None
        self._t = np.zeros(num_envs, dtype=np.int64)

    def _sample(self, envs: np.ndarray, cum: np.ndarray) -> np.ndarray:
        """Inverse-CDF sampling per env, as ``TabularEnv._sample`` (``cum`` one row per env)."""
        x = self._uniforms.take(envs) * cum[:, -1]
        return np.minimum((cum <= x[:, None]).sum(axis=1), cum.shape[1] - 1)

    def _seeds(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise QLearnError(f"{len(seeds)} seeds given for {self.num_envs} envs")
        return seeds

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        mask = np.ones(self.num_envs, dtype=bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            if mask.shape != (self.num_envs,):
                raise QLearnError(f"reset_mask must have shape ({self.num_envs},)")
        envs = np.flatnonzero(mask)
        for i, s in zip(envs.tolist(), np.array(self._seeds(seed), dtype=object)[envs]):
            if s is not None:
                self._uniforms.reseed(i, np.random.default_rng(s))
        state = np.zeros(self.num_envs, dtype=np.int64) if self.state is None else self.state
        state[envs] = self._sample(
            envs, np.broadcast_to(self._start_cum, (len(envs), self.mdp.n_states))
        )
        self.state = state
        self._t[envs] = 0
        return state.copy(), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        if self.state is None:
            raise QLearnError("call reset() before step()")
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or a.dtype.kind not in "iu":
            raise ActionError(f"actions must be an integer array of shape ({self.num_envs},)")
        if ((a < 0) | (a >= self.mdp.n_actions)).any():
            i = int(np.flatnonzero((a < 0) | (a >= self.mdp.n_actions))[0])
            raise ActionError(f"env {i}: action {a[i]} is outside 0..{self.mdp.n_actions - 1}")
        s = self.state
        every = np.arange(self.num_envs)
        nxt = self._sample(every, self._cum[s, a])
        rewards = self.mdp.R[s, a, nxt]
        self._t += 1
        terminated = self.mdp.terminal[nxt]
        truncated = np.zeros(self.num_envs, dtype=bool)
        if self.max_steps is not None:
            truncated = (self._t >= self.max_steps) & ~terminated
        ended = terminated | truncated
        info: dict[str, Any] = {}
        if ended.any():
            done = np.flatnonzero(ended)
            info = {
                "final_obs": np.where(ended, nxt, 0),
                "_final_obs": ended,
                "final_info": {},
                "_final_info": ended.copy(),
            }
            nxt[done] = self._sample(
                done, np.broadcast_to(self._start_cum, (len(done), self.mdp.n_states))
            )
            self._t[done] = 0
        self.state = nxt
        return nxt.copy(), rewards, terminated, truncated, info
