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
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from qlearn.errors import ObservationError, QLearnError, RewardError
from qlearn.history import History
from qlearn.learner import QLearner, State
from qlearn.schedules import Schedule, as_schedule, schedule_to_dict


class Env(Protocol):
    """The part of the Gymnasium ``Env`` API the loops use."""

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple: ...

    def step(self, action: int) -> tuple: ...


@dataclass(frozen=True)
class EpisodeRecord:
    """What one episode produced; passed to callbacks and stored in the History."""

    episode: int
    total_reward: float
    length: int
    terminated: bool
    truncated: bool
    epsilon: float | None
    alpha: float | None
    info: dict[str, Any] = field(default_factory=dict)


Callback = Callable[[EpisodeRecord, QLearner], "bool | None"]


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


def _finite_reward(reward: float, step: int) -> float:
    try:
        ok = -math.inf < reward < math.inf
    except TypeError:
        ok = False
    if not ok:
        raise RewardError(f"step {step}: env returned reward {reward!r}, not a finite number")
    return reward


def run_episode(
    env: Env, agent: QLearner, state_of, max_steps, *, learn: bool, seed=None, episode: int = 0
):
    """Plays one episode: epsilon-greedy with updates if ``learn``, greedy without otherwise.

    Returns:
        (total reward, length, terminated, truncated, last info).

    Raises:
        QLearnError: A bad observation, state or reward, with the episode number added.
    """
    try:
        return _play(env, agent, state_of, max_steps, learn, seed)
    except QLearnError as exc:
        raise type(exc)(f"episode {episode}: {exc}") from exc


def _play(env: Env, agent: QLearner, state_of, max_steps, learn: bool, seed):
    """The body of ``run_episode``."""
    obs, info = env.reset(seed=seed)
    state = state_of(obs)
    action = agent.act(state) if learn else agent.greedy(state)
    total, t, terminated, truncated = 0.0, 0, False, False
    while action is not None:
        obs, reward, terminated, truncated, info = env.step(action)
        t += 1
        next_state = state_of(obs)
        truncated = bool(truncated) or (max_steps is not None and t >= max_steps)
        terminated = bool(terminated)
        if learn:
            action = agent.step_update(state, action, reward, next_state, terminated, truncated)
        else:
            _finite_reward(reward, t)
            action = None if terminated or truncated else agent.greedy(next_state)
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
) -> History:
    """Runs ``episodes`` episodes of Q-learning and returns their History.

    Before each episode, epsilon and alpha are set from their schedules at the learner's
    episode count (``agent.episodes_trained``), so a resumed run continues the schedules.

    Args:
        env: Environment with the Gymnasium reset/step API.
        agent: The learner; its table is updated in place.
        episodes: Number of episodes to run.
        max_steps: Truncate an episode after this many steps (None: leave it to the env).
        state_of: Observation -> state (default ``as_state``; e.g. a Discretizer).
        epsilon, alpha: A number or a schedule; None uses the agent's saved schedule if it has
            one, else keeps its current value.
        callback: Called as ``callback(record, agent)`` after each episode; returning True
            stops training.
        seed: Passed to the first ``env.reset`` (later resets continue the env's generator).

    Implements: the study, Q-Learning training procedure (Table I budget via QConfig).
    """
    state_of = state_of or as_state
    epsilon_s = _pick(epsilon, agent.epsilon_schedule, agent.epsilon)
    alpha_s = _pick(alpha, agent.alpha_schedule, agent.alpha)
    agent.epsilon_schedule, agent.alpha_schedule = epsilon_s, alpha_s
    history = History(meta=_run_meta("train", agent, episodes, max_steps, seed))
    for k in range(episodes):
        episode = agent.episodes_trained
        agent.epsilon, agent.alpha = epsilon_s(episode), alpha_s(episode)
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
    history = History(meta=_run_meta("evaluate", agent, episodes, max_steps, seed))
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


def print_progress(every: int = 100, file=None) -> Callback:
    """A callback printing the mean reward of the last ``every`` episodes, every ``every``."""
    window: list[float] = []

    def report(record: EpisodeRecord, agent: QLearner) -> None:
        window.append(record.total_reward)
        if len(window) == every:
            eps = "" if record.epsilon is None else f" epsilon {record.epsilon:.4f}"
            print(
                f"episode {record.episode + 1}: mean reward {sum(window) / every:.3f}{eps}",
                file=file or sys.stdout,
                flush=True,
            )
            window.clear()

    return report


def _pick(given, saved, current: float) -> Schedule:
    if given is not None:
        return as_schedule(given)
    return saved if saved is not None else as_schedule(current)


def _run_meta(mode: str, agent: QLearner, episodes: int, max_steps, seed) -> dict[str, Any]:
    """The run's settings, stored next to its results (CleanRL style)."""
    return {
        "mode": mode,
        "episodes": episodes,
        "max_steps": max_steps,
        "seed": seed,
        "state_shape": list(agent.state_shape),
        "n_actions": agent.n_actions,
        "gamma": agent.gamma,
        "alpha": agent.alpha,
        "epsilon": agent.epsilon,
        "initial_value": agent.initial_value,
        "epsilon_schedule": _describe(agent.epsilon_schedule) if mode == "train" else None,
        "alpha_schedule": _describe(agent.alpha_schedule) if mode == "train" else None,
        "episodes_trained_before": agent.episodes_trained,
    }


def _describe(schedule) -> dict | str | None:
    if schedule is None:
        return None
    return schedule_to_dict(schedule) or repr(schedule)
