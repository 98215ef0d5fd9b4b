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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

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

    Dicts saved while the radar fields were QConfig's still load: ``from_dict`` skips their
    keys (``FORMER_STATE_KEYS``), and ``QConfig(n_radars=...)`` is a TypeError that says where
    the field went.
    """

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

    def __new__(cls, *args: Any, **kwargs: Any) -> QConfig:
        """Refuse a former radar field by name, saying where it went (the constructor that
        ``dataclass`` writes would only say "unexpected keyword argument")."""
        former = [name for name in FORMER_STATE_KEYS if name in kwargs]
        if former:
            raise TypeError(
                f"QConfig got the former field(s) {former}: the radar state is the problem's, "
                "not the learner's; the study's is study.q_state.RadarState, and the table's "
                "shape reaches the learner as make_learner(state_shape=...) or "
                "make_learner(discretizer=...)"
            )
        return super().__new__(cls)

    def __post_init__(self) -> None:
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

        Raises:
            TypeError: neither ``state_shape`` nor ``discretizer`` is given (the state is the
                problem's: QConfig holds none).
        """
        if state_shape is None:
            if discretizer is None:
                raise TypeError(
                    "QConfig.make_learner needs state_shape= or discretizer=: the state is the "
                    "problem's (the study's: study.q_state.RadarState().discretizer())"
                )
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

        The keys of ``FORMER_STATE_KEYS`` are skipped: a dict saved while the radar fields were
        QConfig's (an old run's ``qconfig.json``, a table's recorded qconfig) holds them, and
        they describe the problem's state, which a QConfig no longer holds. The program that
        saved them reads them from the same dict (the study: ``study.q_state.split_settings``
        and ``recorded_state`` make them the run's ``RadarState``); refusing them would make
        every old file unreadable, and keeping them would give QConfig a state again.

        Raises:
            QConfigError: An unknown key (the message lists the valid ones) or a bad value.
        """
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(names) - set(FORMER_STATE_KEYS))
        if unknown:
            raise QConfigError(f"QConfig: unknown key(s) {unknown}; valid keys are {names}")
        return cls(**{k: v for k, v in data.items() if k not in FORMER_STATE_KEYS})

    def table(self) -> str:
        """The settings as a two-column Markdown table (logged next to a run's results)."""
        lines = ["| parameter | value |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in self.to_dict().items()]
        return "\n".join(lines)


FORMER_STATE_KEYS = ("n_radars", "buckets", "radar_low", "radar_high")
"""The keys QConfig dicts held before the radar state left QConfig for the study
(``study.q_state.RadarState``): ``from_dict`` skips them, the constructor refuses them by name."""


def _check_type(name: str, value: Any, annotation: str) -> None:
    wanted = {"int": numbers.Integral, "float": numbers.Real, "str": str}[str(annotation)]
    if isinstance(value, bool) or not isinstance(value, wanted):
        raise QConfigError(f"QConfig.{name} must be {annotation}, got {value!r}")


def _check_range(name: str, value: float, low: float, high: float) -> None:
    if not low <= value <= high:
        raise QConfigError(f"QConfig.{name} must be in [{low}, {high}], got {value}")
