"""train_batch: K Q-learners in lockstep on one vector env (Gymnasium 1.x, same-step autoreset).

Learner k of the ``BatchQLearner`` learns on env k of the vector env. Each lockstep step sends
one action per env; every learner still in training updates its table on its own transition
and picks its next action, all in one ``BatchQLearner.step_update`` call. The semantics are
``qlearn.train``'s, per learner: no bootstrap from terminated, bootstrap from truncated (by the
env or by ``max_steps``), epsilon and alpha set from the learner's schedules at the start of
each of its episodes, from its own episode count. So learner k of ``train_batch`` ends with the
table, the random state and the History of ``train`` on env k alone (tests/qlearn/test_batch.py
checks it bit for bit), as long as env k gives the same episodes as a single env would.

The env must reset an ended episode inside ``step`` (Gymnasium's ``AutoresetMode.SAME_STEP``):
``obs[i]`` is then the first observation of env i's next episode and ``info["final_obs"][i]``
the last of the ended one. An episode that ``max_steps`` cuts short, the env does not know
about: ``train_batch`` resets that env alone with ``reset(options={"reset_mask": mask})``.

A learner that has run its episodes stops: it no longer updates or draws random numbers, so
it ends exactly at an episode boundary. Its env keeps being stepped (with action 0) until every
learner is done, because a vector env steps all its envs; its results are ignored. Training in
chunks (``train_batch(..., 30)`` twice) therefore resumes bit for bit when each env's episodes
depend only on its actions and its reset (like the simulator, or a deterministic MDP); an env
with its own random stream has moved on during those ignored steps.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from qlearn.batch import BatchQLearner
from qlearn.discretize import Discretizer
from qlearn.errors import ObservationError, QLearnError
from qlearn.history import EpisodeRecord, History, run_meta
from qlearn.schedules import Schedule, resolve_schedule

SAME_STEP = "SameStep"  # Gymnasium's AutoresetMode.SAME_STEP.value

BatchCallback = Callable[[int, EpisodeRecord, BatchQLearner], "bool | None"]
PerLearner = float | Schedule | Sequence[float | Schedule] | None


class VectorEnv(Protocol):
    """The part of Gymnasium's ``VectorEnv`` API ``train_batch`` uses."""

    num_envs: int
    metadata: dict[str, Any]

    def reset(self, *, seed: Any = None, options: dict | None = None) -> tuple: ...

    def step(self, actions: np.ndarray) -> tuple: ...


def as_states(obs: Any) -> np.ndarray:
    """The default batch ``state_of``: integer observations (n,) or (n, d) as states (n, d).

    Raises:
        ObservationError: Non-integer observations (pass a Discretizer instead).
    """
    states = np.asarray(obs)
    if states.dtype.kind not in "iu" or states.ndim not in (1, 2):
        raise ObservationError(
            f"observations of dtype {states.dtype} and shape {states.shape} are not integer "
            "states; pass state_of=Discretizer(...) (or a function of the (n, d) batch)"
        )
    return states.reshape(len(states), -1)


def _state_function(state_of: Any) -> Callable[[Any], np.ndarray]:
    if state_of is None:
        return as_states
    if isinstance(state_of, Discretizer):
        return state_of.transform
    return state_of


def env_info(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Env i's entries of a Gymnasium vector ``info`` (arrays with ``_key`` masks)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        mask = info.get("_" + key)
        if (
            key.startswith("_")
            or key in ("final_obs", "final_info")
            or (mask is not None and not mask[i])
        ):
            continue
        out[key] = env_info(value, i) if isinstance(value, dict) else value[i]
    return out


def _per_learner(name: str, value: Any, n: int) -> list[Any]:
    """One entry per learner from one value (applied to all) or a list of n values."""
    if isinstance(value, (list, tuple, np.ndarray)):
        if len(value) != n:
            raise QLearnError(f"{name} has {len(value)} entries for {n} learners")
        return list(value)
    return [value] * n


def _env_seeds(seed: Any, n: int) -> list[int | None]:
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + k for k in range(n)]
    return [None if s is None else int(s) for s in _per_learner("seed", list(seed), n)]


def _check_env(vec_env: VectorEnv, n: int) -> None:
    if getattr(vec_env, "num_envs", None) != n:
        raise QLearnError(
            f"the vector env has {getattr(vec_env, 'num_envs', None)} envs for {n} learners"
        )
    mode = getattr(vec_env, "metadata", {}).get("autoreset_mode")
    if getattr(mode, "value", mode) != SAME_STEP:
        raise QLearnError(
            f"train_batch needs a vector env with same-step autoreset "
            f"(metadata['autoreset_mode'] = AutoresetMode.SAME_STEP), got {mode!r}"
        )


def train_batch(
    vec_env: VectorEnv,
    batch: BatchQLearner,
    episodes: int | Sequence[int],
    *,
    max_steps: int | None = None,
    state_of: Discretizer | Callable[[Any], np.ndarray] | None = None,
    epsilon: PerLearner = None,
    alpha: PerLearner = None,
    callback: BatchCallback | None = None,
    seed: int | Sequence[int | None] | None = None,
) -> list[History]:
    """Runs ``episodes`` episodes of Q-learning for every learner of ``batch``, in lockstep.

    Args:
        vec_env: A vector env with ``batch.n_learners`` envs and same-step autoreset.
        batch: The learners; their tables are updated in place.
        episodes: Episodes per learner (one number for all, or one per learner).
        max_steps: Truncate an episode after this many steps (None: leave it to the env).
        state_of: Observations (n, ...) -> states (n, d): default ``as_states``; a
            Discretizer uses its ``transform``.
        epsilon: A number or a schedule for all learners, or one per learner; None uses each
            learner's saved schedule if it has one, else keeps its current value.
        alpha: The same for the learning rate.
        callback: Called as ``callback(k, record, batch)`` after each episode of learner k;
            returning True stops learner k.
        seed: Passed to the first ``vec_env.reset`` (env k gets ``seed + k``, or ``seed[k]``).

    Returns:
        One History per learner, equal to the History ``train`` would give it.

    Implements: the study, Q-Learning training procedure, for K learners at once.
    """
    n = batch.n_learners
    _check_env(vec_env, n)
    counts = [int(e) for e in _per_learner("episodes", episodes, n)]
    if min(counts) < 0:
        raise QLearnError(f"episodes must be >= 0, got {episodes!r}")
    eps_given, alpha_given = _per_learner("epsilon", epsilon, n), _per_learner("alpha", alpha, n)
    histories = []
    for k, env_seed in enumerate(_env_seeds(seed, n)):
        settings = batch.settings(k)
        eps = resolve_schedule(eps_given[k], batch.epsilon_schedules[k], settings["epsilon"])
        alp = resolve_schedule(alpha_given[k], batch.alpha_schedules[k], settings["alpha"])
        batch.epsilon_schedules[k], batch.alpha_schedules[k] = eps, alp
        meta = run_meta("train", counts[k], max_steps, env_seed, settings, (eps, alp))
        histories.append(History(meta=meta, first_episode=int(batch.episodes_trained[k])))
    run = _Lockstep(vec_env, batch, _state_function(state_of), max_steps, callback, histories)
    run.start(np.array(counts, dtype=np.int64), seed)
    while run.learning.size:
        run.step()
    return histories


class _Lockstep:
    """The state of one ``train_batch`` run between lockstep steps."""

    def __init__(
        self,
        vec_env: VectorEnv,
        batch: BatchQLearner,
        to_states: Callable[[Any], np.ndarray],
        max_steps: int | None,
        callback: BatchCallback | None,
        histories: list[History],
    ) -> None:
        self.env, self.batch, self.to_states = vec_env, batch, to_states
        self.max_steps, self.callback, self.histories = max_steps, callback, histories
        n = batch.n_learners
        self.t = np.zeros(n, dtype=np.int64)
        self.totals = np.zeros(n)
        self.actions = np.zeros(n, dtype=np.int64)
        self.remaining = np.zeros(n, dtype=np.int64)
        self.learning = np.zeros(0, dtype=np.int64)
        self.states = np.zeros((n, 0), dtype=np.int64)

    def start(self, counts: np.ndarray, seed: Any) -> None:
        """Resets the env and picks every learner's first action."""
        obs, _ = self.env.reset(seed=seed)
        self.states = self._states(obs)
        self.remaining = counts.copy()
        self.learning = np.flatnonzero(counts > 0)
        self.batch.start_episodes(self.learning)
        L = self.learning
        self.actions[L] = self._guarded(self.batch.act, self.states[L], L)

    def _states(self, obs: Any) -> np.ndarray:
        states = np.asarray(self.to_states(obs))
        if states.ndim != 2 or len(states) != self.batch.n_learners:
            raise ObservationError(
                f"state_of gave shape {states.shape}, expected ({self.batch.n_learners}, d)"
            )
        return states

    def _guarded(self, method: Callable, *args: Any) -> np.ndarray:
        """``method(*args)``, with a learner's error extended by its episode and step."""
        try:
            return method(*args)
        except QLearnError as exc:
            k = exc.learner
            if k is None:
                raise
            message = str(exc).removeprefix(f"learner {k}: ")
            episode = int(self.batch.episodes_trained[k])
            error = type(exc)(f"learner {k}: episode {episode}: step {self.t[k]}: {message}")
            error.learner = k
            raise error from exc

    def step(self) -> None:
        """One step of every env; every learning learner updates and acts."""
        obs, rewards, terminated, truncated, info = self.env.step(self.actions)
        rewards = np.asarray(rewards, dtype=float)
        terminated = np.asarray(terminated, dtype=bool)
        env_ended = terminated | np.asarray(truncated, dtype=bool)
        starts = self._states(obs)  # for an ended env: the first state of its next episode
        next_states = starts.copy()
        if env_ended.any():
            next_states[env_ended] = self._final_states(info, env_ended)
        self.t += 1
        truncated = np.array(truncated, dtype=bool)
        if self.max_steps is not None:
            truncated |= self.t >= self.max_steps
        L = self.learning
        everyone = len(L) == self.batch.n_learners  # then no gathers: the fast path
        sel = slice(None) if everyone else L
        self.totals[sel] += rewards[sel]
        step = (self.states[sel], self.actions[sel], rewards[sel], next_states[sel])
        self.actions[sel] = self._guarded(
            self.batch.step_update, *step, terminated[sel], truncated[sel], None if everyone else L
        )
        ends = terminated | truncated
        ended = np.flatnonzero(ends) if everyone else L[ends[L]]
        self.states = next_states
        self.states[ended] = starts[ended]
        if ended.size:
            self._end_episodes(ended, terminated, truncated, env_ended, info)

    def _final_states(self, info: dict[str, Any], ended: np.ndarray) -> np.ndarray:
        if "final_obs" not in info:
            raise QLearnError(
                "an env ended its episode but info has no 'final_obs': train_batch needs "
                "same-step autoreset (Gymnasium AutoresetMode.SAME_STEP)"
            )
        final = info["final_obs"]
        rows = np.flatnonzero(ended)
        if isinstance(final, np.ndarray) and final.dtype != object:
            return self._states_of_rows(final[rows], rows)
        return self._states_of_rows(np.stack([final[i] for i in rows]), rows)

    def _states_of_rows(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        states = np.asarray(self.to_states(obs))
        return states.reshape(len(rows), -1)

    def _end_episodes(
        self,
        ended: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
        env_ended: np.ndarray,
        info: dict[str, Any],
    ) -> None:
        """Records the ended episodes, then starts the next episode of learners that go on."""
        batch = self.batch
        for k in ended.tolist():
            final_info = info.get("final_info", {}) if env_ended[k] else info
            record = EpisodeRecord(
                episode=int(batch.episodes_trained[k]),
                total_reward=float(self.totals[k]),
                length=int(self.t[k]),
                terminated=bool(terminated[k]),
                truncated=bool(truncated[k]),
                epsilon=float(batch.epsilon[k]),
                alpha=float(batch.alpha[k]),
                info=env_info(final_info, k) if final_info else {},
            )
            batch.episodes_trained[k] += 1
            self.histories[k].append(record)
            self.remaining[k] -= 1
            if self.callback is not None and self.callback(k, record, batch) is True:
                self.remaining[k] = 0
        self.t[ended] = 0
        self.totals[ended] = 0.0
        going = ended[self.remaining[ended] > 0]
        cut_short = going[~env_ended[going]]  # truncated by max_steps: the env did not reset
        if cut_short.size:
            mask = np.zeros(batch.n_learners, dtype=bool)
            mask[cut_short] = True
            obs, _ = self.env.reset(options={"reset_mask": mask})
            self.states[cut_short] = self._states(obs)[cut_short]
        batch.start_episodes(going)
        self.actions[going] = self._guarded(batch.act, self.states[going], going)
        done = ended[self.remaining[ended] <= 0]
        self.actions[done] = 0
        self.learning = np.setdiff1d(self.learning, done)
