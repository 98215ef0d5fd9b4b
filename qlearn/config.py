"""QConfig: every Q-learning hyperparameter in one frozen dataclass, one docstring line per field.

The defaults are the study's Table I. Table I gives the start and end of epsilon (0.8 -> 0.001)
and of the learning rate (0.8 -> 0.4) but not the form of the decay. Our reading, used by the
defaults and ``QConfig.paper()``: an exponential per-episode decay (``ExponentialDecay``) whose
floor is reached at half of training (episode 15,000 of 30,000), leaving the second half to
near-greedy refinement at the floor values. ``decay="linear"`` and ``decay_fraction`` select the
other readings. Under a step budget (``study compare``), ``decay_steps`` runs the same decay by
environment steps instead (``StepDecay``): the floors are reached at that step.

Implements: the study, Table I (Q-learning hyperparameters).
"""

from __future__ import annotations

import dataclasses
import numbers
import warnings
from collections.abc import Sequence
from dataclasses import InitVar, dataclass
from typing import Any, ClassVar

from qlearn.discretize import Discretizer
from qlearn.errors import QConfigError
from qlearn.learner import QLearner
from qlearn.schedules import ExponentialDecay, LinearDecay, Schedule, StepDecay


@dataclass(frozen=True)
class QConfig:
    """Q-learning settings; the defaults are the study's Table I (see module docstring).

    The learner's hyperparameters only: what a state is (how many radars, how many buckets
    over which range) is the problem's, not the learner's, and the study keeps it in
    ``study.q_state.RadarState``. The table's shape reaches the learner directly:
    ``make_learner(n_actions, state_shape=...)`` or ``make_learner(n_actions,
    discretizer=...)``. ``buckets`` left with the radar fields: with ``radar_low`` and
    ``radar_high`` it fixes one discretisation, and the three must change together.

    Deprecated for one release: ``QConfig(n_radars=..., buckets=..., radar_low=...,
    radar_high=...)`` (and such keys in ``from_dict``), the attributes of those names,
    ``state_shape`` and ``discretizer()``; each warns with a ``DeprecationWarning`` naming
    where the field went. The values given are kept in ``legacy_state_fields`` and used by
    ``state_shape``, ``discretizer()`` and a ``make_learner`` call given no state shape.
    """

    legacy_state_fields: ClassVar[dict[str, Any]] = {}
    """The deprecated radar fields given to this QConfig (empty when none was given)."""

    train_episodes: int = 30_000
    """Training episodes (Table I)."""
    test_episodes: int = 100
    """Greedy test episodes after training (Table I)."""
    max_steps: int = 2000
    """Steps per episode before truncation (Table I)."""
    epsilon_start: float = 0.8
    """Exploration probability at episode 0 (Table I)."""
    epsilon_end: float = 0.001
    """Exploration floor, epsilon_min (Table I)."""
    alpha_start: float = 0.8
    """Learning rate at episode 0 (Table I)."""
    alpha_end: float = 0.4
    """Learning-rate floor, alpha_min (Table I)."""
    gamma: float = 0.99
    """Discount factor (Table I)."""
    decay: str = "exponential"
    """Form of the epsilon and alpha decay: "exponential" or "linear" (our reading)."""
    decay_fraction: float = 0.5
    """Fraction of train_episodes after which both floors are reached (our reading)."""
    decay_steps: int = 0
    """0: decay by episodes (decay_fraction); > 0: floors reached at this env step instead."""
    initial_value: float = 0.0
    """Initial value of every Q-table entry."""
    seed: int = 0
    """Seed of the learner's random generator."""
    n_radars: InitVar[int | None] = None
    """Deprecated: the study's ``study.q_state.RadarState.n_radars`` (not a QConfig field)."""
    buckets: InitVar[int | None] = None
    """Deprecated: the study's ``study.q_state.RadarState.buckets`` (not a QConfig field)."""
    radar_low: InitVar[float | None] = None
    """Deprecated: the study's ``study.q_state.RadarState.radar_low`` (not a QConfig field)."""
    radar_high: InitVar[float | None] = None
    """Deprecated: the study's ``study.q_state.RadarState.radar_high`` (not a QConfig field)."""

    def __post_init__(
        self,
        n_radars: int | None,
        buckets: int | None,
        radar_low: float | None,
        radar_high: float | None,
    ) -> None:
        for f in dataclasses.fields(self):
            _check_type(f.name, getattr(self, f.name), str(f.type))
        for name in ("epsilon_start", "epsilon_end", "alpha_start", "alpha_end", "gamma"):
            _check_range(name, getattr(self, name), 0.0, 1.0)
        _check_range("decay_fraction", self.decay_fraction, 1e-9, 1.0)
        if self.decay_steps < 0:
            raise QConfigError(f"QConfig.decay_steps must be >= 0, got {self.decay_steps}")
        for name in ("train_episodes", "test_episodes", "max_steps"):
            if getattr(self, name) < 1:
                raise QConfigError(f"QConfig.{name} must be >= 1, got {getattr(self, name)}")
        if self.decay not in ("exponential", "linear"):
            raise QConfigError(
                f'QConfig.decay must be "exponential" or "linear", not {self.decay!r}'
            )
        for name in ("epsilon", "alpha"):
            start, end = getattr(self, f"{name}_start"), getattr(self, f"{name}_end")
            if end > start:
                raise QConfigError(
                    f"QConfig.{name}_end must not exceed {name}_start, got {end} > {start}"
                )
        for name in ("epsilon_end", "alpha_end"):
            if self.decay == "exponential" and getattr(self, name) <= 0.0:
                raise QConfigError(
                    f"QConfig.{name}: exponential decay needs {name} > 0, got "
                    f'{getattr(self, name)} (or use decay="linear")'
                )
        given = {
            "n_radars": n_radars,
            "buckets": buckets,
            "radar_low": radar_low,
            "radar_high": radar_high,
        }
        object.__setattr__(self, "legacy_state_fields", _legacy_state(given))

    @classmethod
    def paper(cls) -> QConfig:
        """The study's Table I, with our documented reading of the decay form."""
        return cls()

    @classmethod
    def quick(cls) -> QConfig:
        """A small budget for smoke tests and demos (300 episodes of at most 500 steps)."""
        return cls(train_episodes=300, test_episodes=10, max_steps=500)

    @property
    def decay_episodes(self) -> int:
        """Episode at which epsilon and alpha reach their floors."""
        return max(1, round(self.decay_fraction * self.train_episodes))

    @property
    def state_shape(self) -> tuple[int, ...]:
        """Deprecated: ``study.q_state.RadarState.state_shape`` (or the learner's own
        ``state_shape``). The shape of the deprecated radar fields, (11,) * 5 by default."""
        _warn_moved("state_shape", "state_shape")
        return _legacy_discretizer(self.legacy_state_fields).shape

    def epsilon_schedule(self) -> Schedule:
        """Epsilon per episode: epsilon_start -> epsilon_end over decay_episodes (or over
        decay_steps environment steps)."""
        return self._schedule(self.epsilon_start, self.epsilon_end)

    def alpha_schedule(self) -> Schedule:
        """Learning rate per episode: alpha_start -> alpha_end over decay_episodes (or over
        decay_steps environment steps)."""
        return self._schedule(self.alpha_start, self.alpha_end)

    def _schedule(self, start: float, end: float) -> Schedule:
        if self.decay_steps > 0:
            return StepDecay(start, end, self.decay_steps, form=self.decay)
        if self.decay == "linear":
            return LinearDecay(start, end, self.decay_episodes)
        return ExponentialDecay.reaching(start, end, self.decay_episodes)

    def discretizer(self) -> Discretizer:
        """Deprecated: ``study.q_state.RadarState.discretizer()``. The Discretizer of the
        deprecated radar fields (the study's ``Discretizer(0, 220, 11, dims=5)`` by default)."""
        _warn_moved("discretizer()", "discretizer()")
        return _legacy_discretizer(self.legacy_state_fields)

    def make_learner(
        self,
        n_actions: int,
        action_names: Sequence[str] | None = None,
        seed: int | None = None,
        *,
        state_shape: int | Sequence[int] | None = None,
        discretizer: Discretizer | None = None,
    ) -> QLearner:
        """A fresh QLearner for this config (seed defaults to ``self.seed``).

        Args:
            n_actions: Number of actions.
            action_names: Optional names of the actions, saved with the table.
            seed: The learner's seed; ``self.seed`` when None.
            state_shape: The table's state shape; ``discretizer.shape`` when None.
            discretizer: Optional Discretizer of the observations, saved with the table.

        Giving neither ``state_shape`` nor ``discretizer`` is deprecated: the learner then
        gets the deprecated radar fields' Discretizer (the study's, (11,) * 5 states).
        """
        if state_shape is None and discretizer is None:
            warnings.warn(
                "QConfig.make_learner without state_shape= or discretizer= is deprecated: the "
                "state is the problem's (the study's: study.q_state.RadarState().discretizer())",
                DeprecationWarning,
                stacklevel=2,
            )
            discretizer = _legacy_discretizer(self.legacy_state_fields)
        if state_shape is None:
            assert discretizer is not None
            state_shape = discretizer.shape
        agent = QLearner(
            state_shape,
            n_actions,
            alpha=self.alpha_start,
            gamma=self.gamma,
            epsilon=self.epsilon_start,
            initial_value=self.initial_value,
            seed=self.seed if seed is None else seed,
            action_names=action_names,
            discretizer=discretizer,
            metadata={"qconfig": self.to_dict()},
        )
        agent.epsilon_schedule = self.epsilon_schedule()
        agent.alpha_schedule = self.alpha_schedule()
        return agent

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> QConfig:
        """A QConfig from a dict; missing keys take their defaults.

        The deprecated radar keys (a dict saved before they left QConfig) are accepted as
        the constructor accepts them, with a DeprecationWarning; ``study.q_state.
        split_settings`` separates them from a saved dict first.

        Raises:
            QConfigError: An unknown key (the message lists the valid ones) or a bad value.
        """
        names = [f.name for f in dataclasses.fields(cls)] + list(_MOVED)
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise QConfigError(f"QConfig: unknown key(s) {unknown}; valid keys are {names}")
        return cls(**data)

    def table(self) -> str:
        """The settings as a two-column Markdown table (logged next to a run's results)."""
        lines = ["| parameter | value |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in self.to_dict().items()]
        return "\n".join(lines)


_MOVED = {"n_radars": 5, "buckets": 11, "radar_low": 0.0, "radar_high": 220.0}
"""The fields that left QConfig for the study (``study.q_state.RadarState``), with the values
they had by default."""


def _warn_moved(name: str, new: str, stacklevel: int = 3) -> None:
    """One DeprecationWarning naming the moved name(s) (comma-separated) and their new home."""
    olds = ", ".join(f"QConfig.{n.strip()}" for n in name.split(","))
    news = ", ".join(f"study.q_state.RadarState.{n.strip()}" for n in new.split(","))
    warnings.warn(
        f"{olds}: deprecated, the radar state belongs to the study; use {news} (qlearn's "
        "Discretizer and QLearner(state_shape) for other problems)",
        DeprecationWarning,
        stacklevel=stacklevel,
    )


def _legacy_state(given: dict[str, Any]) -> dict[str, Any]:
    """The deprecated radar fields given to QConfig, checked, with one warning naming them."""
    given = {k: v for k, v in given.items() if v is not None}
    if given:
        _warn_moved(",".join(given), ",".join(given), stacklevel=5)
    for name, value in given.items():
        _check_type(name, value, "int" if name in ("n_radars", "buckets") else "float")
        if name in ("n_radars", "buckets") and value < 1:
            raise QConfigError(f"QConfig.{name} must be >= 1, got {value}")
    low, high = (given.get(k, _MOVED[k]) for k in ("radar_low", "radar_high"))
    if high <= low:
        raise QConfigError(
            f"QConfig.radar_high must be greater than radar_low, got radar_high = {high}, "
            f"radar_low = {low}"
        )
    return given


def _legacy_discretizer(fields: dict[str, Any]) -> Discretizer:
    f = {**_MOVED, **fields}
    return Discretizer(f["radar_low"], f["radar_high"], f["buckets"], dims=f["n_radars"])


def _moved_attribute(name: str) -> property:
    def get(self: QConfig) -> Any:
        _warn_moved(name, name)
        return self.legacy_state_fields.get(name, _MOVED[name])

    get.__doc__ = f"Deprecated: ``study.q_state.RadarState.{name}``."
    return property(get)


for _name in _MOVED:  # QConfig().n_radars still reads, with a warning (one release)
    setattr(QConfig, _name, _moved_attribute(_name))


def _check_type(name: str, value: Any, annotation: str) -> None:
    wanted = {"int": numbers.Integral, "float": numbers.Real, "str": str}[str(annotation)]
    if isinstance(value, bool) or not isinstance(value, wanted):
        raise QConfigError(f"QConfig.{name} must be {annotation}, got {value!r}")


def _check_range(name: str, value: float, low: float, high: float) -> None:
    if not low <= value <= high:
        raise QConfigError(f"QConfig.{name} must be in [{low}, {high}], got {value}")
