"""Schedules for epsilon and the learning rate: small frozen objects, called with an episode index
(or, for ``StepDecay``, with the environment steps trained so far).

The study's Table I gives epsilon 0.8 -> 0.001 and alpha 0.8 -> 0.4 over 30,000 episodes but not
the form of the decay. Both usual forms are offered here; ``QConfig.paper()`` documents which
one the paper preset uses (our reading). ``StepDecay`` runs the same decay by environment steps,
for training under a step budget: the floors are then reached at a stated step, whatever the
episodes' lengths. Training loops read a schedule through ``schedule_at``, which passes it the
clock it runs on (``clock``: ``"episodes"``, the default, or ``"env_steps"``).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

from qlearn.errors import ScheduleError


@runtime_checkable
class Schedule(Protocol):
    """Anything callable as ``schedule(t) -> float``, ``t`` counted on the schedule's clock:
    episodes (the default) or environment steps (``StepDecay``, ``clock = "env_steps"``)."""

    def __call__(self, t: int, /) -> float: ...


def _check_finite(name: str, **values: float) -> None:
    for key, value in values.items():
        if not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ScheduleError(f"{name}.{key} must be a finite number, got {value!r}")


def _check_episode(episode: int) -> None:
    if episode < 0:
        raise ScheduleError(f"schedules are defined for episode >= 0, got {episode}")


@dataclass(frozen=True)
class Constant:
    """The same value at every episode.

    Args:
        value: The value returned for every episode.
    """

    value: float

    def __post_init__(self) -> None:
        _check_finite("Constant", value=self.value)

    def __call__(self, episode: int) -> float:
        _check_episode(episode)
        return float(self.value)


@dataclass(frozen=True)
class ExponentialDecay:
    """``max(end, start * rate ** episode)``: multiplied by ``rate`` every episode, floored at end.

    Args:
        start: Value at episode 0.
        end: Floor, with ``0 <= end <= start``.
        rate: Per-episode factor in (0, 1].

    Implements: the study, Table I (epsilon and alpha decay; exponential form is our reading).
    """

    start: float
    end: float
    rate: float

    def __post_init__(self) -> None:
        _check_finite("ExponentialDecay", start=self.start, end=self.end, rate=self.rate)
        if not 0.0 <= self.end <= self.start:
            raise ScheduleError(
                f"ExponentialDecay needs 0 <= end <= start, got start={self.start}, end={self.end}"
            )
        if not 0.0 < self.rate <= 1.0:
            raise ScheduleError(f"ExponentialDecay.rate must be in (0, 1], got {self.rate}")

    @classmethod
    def reaching(cls, start: float, end: float, episodes: int) -> ExponentialDecay:
        """The decay whose value first reaches ``end`` at episode ``episodes``.

        The rate is ``(end / start) ** (1 / episodes)``; ``end`` must be > 0.
        """
        if episodes < 1 or end <= 0.0 or start <= 0.0:
            raise ScheduleError(
                f"ExponentialDecay.reaching needs episodes >= 1 and start, end > 0, got "
                f"start={start}, end={end}, episodes={episodes}"
            )
        return cls(start, end, (end / start) ** (1.0 / episodes))

    def __call__(self, episode: int) -> float:
        _check_episode(episode)
        return max(self.end, self.start * self.rate**episode)


@dataclass(frozen=True)
class LinearDecay:
    """Straight line from ``start`` at episode 0 to ``end`` at episode ``steps``, then ``end``.

    Args:
        start: Value at episode 0.
        end: Value from episode ``steps`` on (may be above or below ``start``).
        steps: Number of episodes the change takes, >= 1.

    Implements: the study, Table I (epsilon and alpha decay; linear form offered as the
    alternative reading).
    """

    start: float
    end: float
    steps: int

    def __post_init__(self) -> None:
        _check_finite("LinearDecay", start=self.start, end=self.end)
        if not isinstance(self.steps, numbers.Integral) or self.steps < 1:
            raise ScheduleError(f"LinearDecay.steps must be an integer >= 1, got {self.steps!r}")

    def __call__(self, episode: int) -> float:
        _check_episode(episode)
        fraction = min(episode / self.steps, 1.0)
        return self.start + (self.end - self.start) * fraction


@dataclass(frozen=True)
class StepDecay:
    """``start`` -> ``end`` over the first ``env_steps`` environment steps, then ``end``.

    Called with the environment steps trained so far, ``t`` (``clock = "env_steps"``; a
    learner's ``updates``, one per step): ``start * (end / start) ** (t / env_steps)`` with
    ``form="exponential"``, ``start + (end - start) * t / env_steps`` with ``"linear"``, and
    exactly ``end`` from ``t = env_steps`` on. The training loops set epsilon and alpha at the
    start of each episode (``schedule_at``), so the value holds for a whole episode.

    Args:
        start: Value at step 0.
        end: Value from step ``env_steps`` on, ``0 <= end <= start`` (``end > 0`` for the
            exponential form).
        env_steps: Environment steps the decay takes, >= 1.
        form: ``"exponential"`` or ``"linear"``.

    Implements: the study, Table I (epsilon 0.8 -> 0.001, alpha 0.8 -> 0.4), with the floors
    reached at a fraction of a step budget (our reading for equal-budget comparisons).
    """

    start: float
    end: float
    env_steps: int
    form: str = "exponential"
    clock: ClassVar[str] = "env_steps"

    def __post_init__(self) -> None:
        _check_finite("StepDecay", start=self.start, end=self.end)
        if not isinstance(self.env_steps, numbers.Integral) or self.env_steps < 1:
            raise ScheduleError(
                f"StepDecay.env_steps must be an integer >= 1, got {self.env_steps!r}"
            )
        if self.form not in ("exponential", "linear"):
            raise ScheduleError(
                f'StepDecay.form must be "exponential" or "linear", got {self.form!r}'
            )
        if not 0.0 <= self.end <= self.start or (self.form == "exponential" and self.end <= 0):
            raise ScheduleError(
                f"StepDecay ({self.form}) needs 0 {'<' if self.form == 'exponential' else '<='} "
                f"end <= start, got start={self.start}, end={self.end}"
            )

    def __call__(self, env_steps: int) -> float:
        if env_steps < 0:
            raise ScheduleError(f"StepDecay is defined for env_steps >= 0, got {env_steps}")
        if env_steps >= self.env_steps:
            return float(self.end)
        fraction = env_steps / self.env_steps
        if self.form == "linear":
            return self.start + (self.end - self.start) * fraction
        return self.start * (self.end / self.start) ** fraction


def schedule_at(schedule: Schedule, episode: int, env_steps: int) -> float:
    """The value of ``schedule`` for an episode that starts after ``env_steps`` environment
    steps of training: ``schedule(env_steps)`` for a schedule whose ``clock`` is
    ``"env_steps"``, ``schedule(episode)`` for any other."""
    if getattr(schedule, "clock", "episodes") == "env_steps":
        return schedule(env_steps)
    return schedule(episode)


_KINDS = {
    "Constant": Constant,
    "ExponentialDecay": ExponentialDecay,
    "LinearDecay": LinearDecay,
    "StepDecay": StepDecay,
}


def as_schedule(value: float | Schedule) -> Schedule:
    """A schedule from a schedule (returned as is) or a number (wrapped in Constant)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return Constant(float(value))
    if callable(value):
        return value
    raise ScheduleError(f"expected a number or a schedule callable, got {value!r}")


def schedule_to_dict(schedule: Schedule) -> dict | None:
    """JSON-ready description of one of this module's schedules (None for other callables)."""
    kind = type(schedule).__name__
    if _KINDS.get(kind) is not type(schedule):
        return None
    return {"kind": kind, **vars(schedule)}


def schedule_from_dict(data: dict) -> Schedule:
    """Inverse of ``schedule_to_dict``.

    Raises:
        ScheduleError: Unknown kind or wrong fields.
    """
    fields = dict(data)
    kind = fields.pop("kind", None)
    if kind not in _KINDS:
        raise ScheduleError(f"unknown schedule kind {kind!r}; expected one of {sorted(_KINDS)}")
    try:
        return _KINDS[kind](**fields)
    except TypeError as exc:
        raise ScheduleError(f"schedule {kind}: {exc}") from exc


def resolve_schedule(
    given: float | Schedule | None, saved: Schedule | None, current: float
) -> Schedule:
    """The schedule a training run uses: the one given, else the learner's saved one, else its
    current value held constant."""
    if given is not None:
        return as_schedule(given)
    return saved if saved is not None else Constant(current)
