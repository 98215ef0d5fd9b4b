"""Training and evaluation loops over any environment with the Gymnasium reset/step API.

The environment needs ``reset(seed=...) -> (obs, info)`` and ``step(action) -> (obs, reward,
terminated, truncated, info)``; nothing else (no Gymnasium import). ``state_of`` maps an
observation to a table state: by default ints and tuples of ints pass through, and a
``Discretizer`` can be passed for continuous observations.

A terminated step (a true terminal state) is not bootstrapped; a truncated one (the env's time
limit, or ``max_steps`` here) is, because the state after it still has a future.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from typing import IO, Any, Protocol

import numpy as np

from qlearn.checks import finite_reward
from qlearn.errors import ObservationError, QLearnError
from qlearn.history import EpisodeRecord, History, run_meta
from qlearn.learner import QLearner, State
from qlearn.schedules import Schedule, resolve_schedule, schedule_at

__all__ = ["as_state", "evaluate", "print_progress", "run_episode", "train"]


class Env(Protocol):
    """The part of the Gymnasium ``Env`` API the loops use."""

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple: ...

    def step(self, action: int) -> tuple: ...


Callback = Callable[[EpisodeRecord, QLearner], "bool | None"]
StateOf = Callable[[Any], State]


def as_state(obs: Any) -> State:
    """The default ``state_of``: an int, a tuple of ints or an integer numpy array, as a state.

    Raises:
        ObservationError: Any other observation (e.g. floats: pass a Discretizer instead).
    """
    if isinstance(obs, (int, np.integer)) and not isinstance(obs, (bool, np.bool_)):
        return int(obs)
    if isinstance(obs, tuple) and all(isinstance(i, (int, np.integer)) for i in obs):
        return obs
    if isinstance(obs, np.ndarray) and obs.dtype.kind in "iu":
        return tuple(obs.tolist()) if obs.ndim else int(obs)
    raise ObservationError(
        f"observation {obs!r} is not an int or a tuple of ints; pass state_of=Discretizer(...) "
        "(or another function) to map it to a table state"
    )


def run_episode(
    env: Env,
    agent: QLearner,
    state_of: StateOf,
    max_steps: int | None,
    *,
    learn: bool,
    seed: int | None = None,
    episode: int = 0,
) -> tuple[float, int, bool, bool, dict]:
    """Plays one episode: epsilon-greedy with updates if ``learn``, greedy without otherwise.

    Returns:
        (total reward, length, terminated, truncated, last info).

    Raises:
        QLearnError: A bad observation, state or reward, with the episode and step added.
    """
    obs, info = env.reset(seed=seed)
    try:
        state = state_of(obs)
        action: int | None = agent.act(state) if learn else agent.greedy(state)
    except QLearnError as exc:
        raise type(exc)(f"episode {episode}: reset: {exc}") from exc
    total, t, terminated, truncated = 0.0, 0, False, False
    while action is not None:
        obs, reward, terminated, truncated, info = env.step(action)
        t += 1
        truncated = bool(truncated) or (max_steps is not None and t >= max_steps)
        terminated = bool(terminated)
        try:
            if type(reward) is not float or not math.isfinite(reward):
                reward = finite_reward(reward)
            next_state = state_of(obs)
            if learn:
                action = agent.step_update(state, action, reward, next_state, terminated, truncated)
            else:
                action = None if terminated or truncated else agent.greedy(next_state)
        except QLearnError as exc:
            raise type(exc)(f"episode {episode}: step {t}: {exc}") from exc
        total += reward
        state = next_state
    return total, t, terminated, truncated, info


def train(
    env: Env,
    agent: QLearner,
    episodes: int,
    *,
    max_steps: int | None = None,
    state_of: Callable[[Any], State] | None = None,
    epsilon: float | Schedule | None = None,
    alpha: float | Schedule | None = None,
    callback: Callback | None = None,
    seed: int | None = None,
    history: History | None = None,
) -> History:
    """Runs ``episodes`` episodes of Q-learning and returns their History.

    Before each episode, epsilon and alpha are set from their schedules at the learner's
    episode count (``agent.episodes_trained``), or, for a schedule that runs by environment
    steps (``qlearn.schedules.StepDecay``), at its step count (``agent.updates``), so a resumed
    run continues the schedules.

    Args:
        env: Environment with the Gymnasium reset/step API.
        agent: The learner; its table is updated in place.
        episodes: Number of episodes to run.
        max_steps: Truncate an episode after this many steps (None: leave it to the env).
        state_of: Observation -> state (default ``as_state``; e.g. a Discretizer).
        epsilon: A number or a schedule; None uses the agent's saved schedule if it has one,
            else keeps its current value.
        alpha: The same for the learning rate.
        callback: Called as ``callback(record, agent)`` after each episode; returning True
            stops training.
        seed: Passed to the first ``env.reset`` (later resets continue the env's generator).
        history: A History to extend instead of a new one, e.g. the log of a resumed run's
            earlier episodes (``History.from_rows``): it must end where the learner's episode
            count stands. Each episode is appended before ``callback`` sees it, so a callback
            holding this History reads the whole log. Its ``meta`` is set to this call's
            settings if it has none.

    Raises:
        QLearnError: ``history`` does not end at ``agent.episodes_trained``.

    Implements: the study, Q-Learning training procedure (Table I budget via QConfig).
    """
    state_of = state_of or as_state
    epsilon_s = resolve_schedule(epsilon, agent.epsilon_schedule, agent.epsilon)
    alpha_s = resolve_schedule(alpha, agent.alpha_schedule, agent.alpha)
    agent.epsilon_schedule, agent.alpha_schedule = epsilon_s, alpha_s
    meta = run_meta("train", episodes, max_steps, seed, _settings(agent), (epsilon_s, alpha_s))
    if history is None:
        history = History(meta=meta, first_episode=agent.episodes_trained)
    elif history.first_episode + len(history) != agent.episodes_trained:
        raise QLearnError(
            f"the History to extend ends before episode {history.first_episode + len(history)}, "
            f"but the learner has trained {agent.episodes_trained} episodes"
        )
    elif not history.meta:
        history.meta = meta
    for k in range(episodes):
        episode = agent.episodes_trained
        steps = agent.updates
        agent.epsilon = schedule_at(epsilon_s, episode, steps)
        agent.alpha = schedule_at(alpha_s, episode, steps)
        result = run_episode(
            env,
            agent,
            state_of,
            max_steps,
            learn=True,
            seed=seed if k == 0 else None,
            episode=episode,
        )
        agent.episodes_trained += 1
        record = EpisodeRecord(episode, *result[:4], agent.epsilon, agent.alpha, result[4])
        history.append(record)
        if callback is not None and callback(record, agent) is True:
            break
    return history


def evaluate(
    env: Env,
    agent: QLearner,
    episodes: int,
    *,
    max_steps: int | None = None,
    state_of: Callable[[Any], State] | None = None,
    callback: Callback | None = None,
    seed: int | None = None,
) -> History:
    """Runs ``episodes`` greedy episodes without learning and returns their History.

    Actions are ``agent.greedy`` (no exploration, no randomness from the agent).

    Implements: the study, Q-Learning inference (100 test episodes, Table I).
    """
    state_of = state_of or as_state
    history = History(meta=run_meta("evaluate", episodes, max_steps, seed, _settings(agent)))
    for k in range(episodes):
        result = run_episode(
            env,
            agent,
            state_of,
            max_steps,
            learn=False,
            seed=seed if k == 0 else None,
            episode=k,
        )
        record = EpisodeRecord(k, *result[:4], None, None, result[4])
        history.append(record)
        if callback is not None and callback(record, agent) is True:
            break
    return history


def print_progress(every: int = 100, file: IO[str] | None = None) -> Callback:
    """A callback printing the mean reward of the last ``every`` episodes, every ``every``."""
    window: list[float] = []

    def report(record: EpisodeRecord, agent: QLearner) -> None:
        window.append(record.total_reward)
        if len(window) == every:
            eps = f" epsilon {record.epsilon:.4f}" if record.epsilon is not None else ""
            print(
                f"episode {record.episode + 1}: mean reward {sum(window) / every:.3f}{eps}",
                file=file or sys.stdout,
                flush=True,
            )
            window.clear()

    return report


def _settings(agent: QLearner) -> dict[str, Any]:
    """The learner's settings that ``run_meta`` records."""
    names = ("state_shape", "n_actions", "gamma", "alpha", "epsilon", "initial_value")
    settings = {name: getattr(agent, name) for name in names}
    settings["episodes_trained"] = agent.episodes_trained
    return settings
