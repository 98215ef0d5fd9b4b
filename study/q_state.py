"""The Q-learner's state in the study: the car's radar readings cut into buckets.

The study's state is the five radar readings, each cut into 11 buckets of 20 px
(``min(int(d / 20), 10)``: a reading of 200 px or more is bucket 10), as in the Q-learning
copies of the tutorial simulator. That is ``qlearn.Discretizer(0, 220, 11, dims=5)``, and the
table of ``RadarState().state_shape`` = ``(11,) * 5`` states.

Why this lives in ``study`` and not in ``qlearn.QConfig``: ``qlearn`` is a tabular Q-learning
library that knows nothing of cars (it never imports ``sim``); how many radars a car has and
what range they read is the car's business, so the encoding of its readings is the study's.
``buckets`` moved here with the three radar fields, although the study's Q-learning section
names the 11 buckets next to Table I's hyperparameters: the bucket count, ``radar_low`` and
``radar_high`` together fix one discretisation (a bucket is ``(radar_high - radar_low) /
buckets`` px wide), so changing one without the others changes the state's meaning; kept in
one object, they cannot drift apart. The learner needs only the table's shape, which
``QLearner`` and ``QConfig.make_learner`` take directly (``state_shape`` or ``discretizer``).

Saved runs: a table written by ``study qlearn`` records this state in its metadata under
``"radar_state"``. Tables and ``qconfig.json`` files written before the move hold the same four
fields inside their QConfig dict; ``split_settings`` and ``recorded_state`` read both forms.

Implements: the study, Q-Learning "States" (five radars, 11 buckets each).
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from qlearn import Discretizer


class RadarStateError(ValueError):
    """A RadarState field, or a recorded one, has a wrong name, type or value."""


@dataclass(frozen=True)
class RadarState:
    """How the study turns the car's radar readings into a Q-table state.

    The defaults are the study's: 5 radars, 11 buckets of 20 px over [0, 220].
    """

    n_radars: int = 5
    """Number of radar readings in the state (the study's car: 5)."""
    radar_low: float = 0.0
    """Lower edge of the first bucket, in the simulator's distance unit (px)."""
    radar_high: float = 220.0
    """Upper edge of the last bucket: 11 buckets of 20 px, as int(d / 20) clipped to 10."""
    buckets: int = 11
    """Buckets per radar reading (the study: 11)."""

    def __post_init__(self) -> None:
        for name in ("n_radars", "buckets"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise RadarStateError(f"RadarState.{name} must be int, got {value!r}")
            if value < 1:
                raise RadarStateError(f"RadarState.{name} must be >= 1, got {value}")
        for name in ("radar_low", "radar_high"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise RadarStateError(f"RadarState.{name} must be float, got {value!r}")
        if not self.radar_high > self.radar_low:
            raise RadarStateError(
                f"RadarState.radar_high must be greater than radar_low, got radar_high = "
                f"{self.radar_high}, radar_low = {self.radar_low}"
            )

    @property
    def state_shape(self) -> tuple[int, ...]:
        """Shape of the state part of the Q-table, e.g. (11, 11, 11, 11, 11)."""
        return (self.buckets,) * self.n_radars

    def discretizer(self) -> Discretizer:
        """Radar readings -> bucket indices, ``buckets`` per radar over [radar_low, radar_high]."""
        return Discretizer(self.radar_low, self.radar_high, self.buckets, dims=self.n_radars)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (as recorded in a table's metadata)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "RadarState") -> RadarState:
        """A RadarState from a dict; missing keys take their defaults.

        Raises:
            RadarStateError: naming ``source``: an unknown key (with the valid ones) or a bad
                value.
        """
        if not isinstance(data, Mapping):
            raise RadarStateError(f"{source}: a radar state must be a dict, got {data!r}")
        unknown = sorted(set(data) - set(STATE_FIELDS))
        if unknown:
            raise RadarStateError(
                f"{source}: unknown key(s) {unknown}; valid keys are {list(STATE_FIELDS)}"
            )
        try:
            return cls(**data)
        except RadarStateError as exc:
            raise RadarStateError(f"{source}: {exc}") from None


STATE_FIELDS = tuple(f.name for f in dataclasses.fields(RadarState))
"""The RadarState field names: also the keys old QConfig dicts held them under
(``qlearn.config.FORMER_STATE_KEYS``, which ``QConfig.from_dict`` skips)."""

STUDY_STATE = RadarState()
"""The study's state: 5 radars, 11 buckets of 20 px over [0, 220]."""


def split_settings(
    data: Mapping[str, Any], source: str = "qconfig"
) -> tuple[dict[str, Any], RadarState | None]:
    """A saved QConfig dict split into its QConfig keys and the radar state it holds.

    Files written before the radar fields left ``QConfig`` (a ``qconfig.json``, a table's
    recorded qconfig) hold ``n_radars``, ``buckets``, ``radar_low`` and ``radar_high`` among
    the QConfig keys; newer ones hold none of them (the state is None then).
    """
    rest = {k: v for k, v in data.items() if k not in STATE_FIELDS}
    found = {k: v for k, v in data.items() if k in STATE_FIELDS}
    return rest, (RadarState.from_dict(found, source) if found else None)


def recorded_state(metadata: Mapping[str, Any] | None, source: str = "table") -> RadarState:
    """The radar state a saved Q-table was trained with: its metadata's ``"radar_state"``, or
    the radar fields of its recorded qconfig (a table written before the move), else the
    study's (a table that records neither: the study never used another)."""
    metadata = metadata or {}
    if "radar_state" in metadata:
        return RadarState.from_dict(metadata["radar_state"], f"{source}: radar_state")
    recorded = metadata.get("qconfig")
    if isinstance(recorded, Mapping):
        _, state = split_settings(recorded, f"{source}: qconfig")
        if state is not None:
            return state
    return STUDY_STATE
