"""Named errors raised by qlearn: every one is a ValueError that says what is wrong and where.

Implements: the project's error convention (docs/CONTRACTS.md, "Errors are named").
"""

from __future__ import annotations


class QLearnError(ValueError):
    """Base class of every qlearn input error.

    Attributes:
        learner: In a ``BatchQLearner``, the index of the learner the error is about (None
            elsewhere), so a loop can add that learner's episode and step to the message.
    """

    learner: int | None = None


class StateError(QLearnError):
    """A state is not a valid index into the Q-table (wrong type, length or out of range)."""


class ActionError(QLearnError):
    """An action is not an integer in ``range(n_actions)``."""


class RewardError(QLearnError):
    """A reward is not a finite real number (NaN, infinite or not a number at all), or is so
    large that the update would make the table non-finite."""


class ObservationError(QLearnError):
    """An observation cannot be mapped to a state (NaN, wrong length, wrong type)."""


class ScheduleError(QLearnError):
    """A schedule's parameters are invalid (for example a decay rate outside (0, 1])."""


class QConfigError(QLearnError):
    """A QConfig field has a wrong name, type or value."""


class QTableFileError(QLearnError):
    """A saved Q-table file is missing, corrupt, or holds a table of another shape."""
