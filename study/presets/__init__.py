"""The study's presets, in one place: NEAT's INI files (beside this module), Q-learning's
``QConfig`` presets and the comparison's budgets, each as ``paper`` (the study's Tables I and
II, exactly) and ``quick`` (a small budget for a first look). The comparison's presets are
TOML files beside this module (``quick.toml``, ``paper.toml``), one key per ``ComparePreset``
field, read with ``study.presets.config_files``.

A leaf module: it imports the libraries' config classes and nothing else of ``study`` (but
its own ``config_files``).

Implements: the study, Table I (Q-learning) and Table II (NEAT).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, dataclass, fields, replace
from pathlib import Path
from typing import Any

from neatlite.config import Config
from qlearn import QConfig
from study.presets.config_files import (
    Bounds,
    ConfigFileError,
    convert_table,
    field_hints,
    read_toml,
)

# -- the preset names ---------------------------------------------------------------------------
PRESET_NAMES = ("paper", "quick")
"""The presets, by name: every registry below (NEAT's INI files and generations, Q-learning's
configs, the learning signals, the comparison's budgets) has one entry per name."""

DEFAULT_PRESET = "quick"
"""The preset of a command, or of a ``study compare`` config, that names none."""

# -- NEAT (Table II): the INI files next to this module ----------------------------------------
PRESETS_DIR = Path(__file__).resolve().parent
NEAT_PRESETS = {"paper": "neat_paper.ini", "quick": "neat_quick.ini"}
NEAT_GENERATIONS = {"paper": 100, "quick": 20}
NEAT_TEST_EPISODES = 10
"""Test drives of a ``study neat`` run's final agent when ``--test-episodes`` is not given,
with either preset (``study.neat_run.run_neat``'s ``test_episodes``)."""

# -- both learners: how a run's final agent is chosen -----------------------------------------
VALIDATION_EPISODES = 5
"""Held-out start poses per training track that choose a run's final agent when no number is
given (``study.anytime.select_final``): the default of ``ComparePreset.validation_episodes``,
``study.anytime.CurvePlan`` and ``study.neat_run.run_neat``. Kept here, not in
``study.anytime``, because this module is a leaf: it imports nothing of ``study``."""

# -- the tests of a run's agents ----------------------------------------------------------------
DEFAULT_LAPS = 3
"""Laps of a test episode (``study.measures``, ``study.evaluate``) and of the progress fitness
(``study.neat_fitness``) when no number is given: the default of ``ComparePreset.laps``."""
CURVE_EPISODES = 3
"""Test episodes per training track at each budget point (``study.anytime.CurvePlan``): the
default of ``ComparePreset.curve_episodes``."""


def preset_config_path(preset: str) -> Path:
    """The INI file of a NEAT preset (``paper``: Table II; ``quick``: a smaller population)."""
    if preset not in NEAT_PRESETS:
        raise ValueError(f"unknown NEAT preset {preset!r}; known: {', '.join(NEAT_PRESETS)}")
    return PRESETS_DIR / NEAT_PRESETS[preset]


def preset_neat_config(
    preset: str,
    ini: str | Path | None = None,
    **overrides: Mapping[str, Any] | None,
) -> Config:
    """A NEAT preset's ``Config`` (``paper``: Table II), read from the preset's INI file or
    from ``ini`` instead when given, with the ``overrides`` that are not None applied.

    ``overrides`` are per section as ``Config.replace`` takes them, e.g.
    ``preset_neat_config("paper", neat={"pop_size": args.pop})``; a key whose value is None
    (an option left out on the command line) keeps the file's value.

    Raises:
        ValueError: ``preset`` is not a NEAT preset (``ini`` not given).
        neatlite.errors.ConfigError: the INI file cannot be used, or an override names an
            unknown section or key.
    """
    config = Config.from_file(ini if ini is not None else preset_config_path(preset))
    changes = {}
    for section, updates in overrides.items():
        given = {key: value for key, value in (updates or {}).items() if value is not None}
        if given:
            changes[section] = given
    return config.replace(**changes) if changes else config


# -- the learning signals of each preset -------------------------------------------------------
LEARNING_SIGNALS = {"paper": ("study", "study"), "quick": ("progress", "progress")}
"""(NEAT fitness, Q reward) by preset when none is given: the study's own with ``paper``, the
signed centre-line progress otherwise (``study.neat_fitness``, ``sim.rewards``)."""


# -- Q-learning (Table I) ----------------------------------------------------------------------
Q_PRESETS = {"paper": QConfig.paper, "quick": QConfig.quick}


def preset_qconfig(preset: str, **overrides) -> QConfig:
    """A Q-learning preset's ``QConfig`` (``paper``: Table I), with the ``overrides`` that are
    not None applied."""
    if preset not in Q_PRESETS:
        raise ValueError(f"unknown Q-learning preset {preset!r}; known: {', '.join(Q_PRESETS)}")
    base = Q_PRESETS[preset]().to_dict()
    base.update({k: v for k, v in overrides.items() if v is not None})
    return QConfig.from_dict(base)


# -- the comparison's budgets ------------------------------------------------------------------
@dataclass(frozen=True)
class ComparePreset:
    """The budgets of one comparison (a CleanRL-style table of visible settings).

    Every field is a key of the preset files and of a ``study compare --config`` file, with
    the field's name: a field added here (with a default) is settable from them at once.
    """

    seeds: int  #: seeds per learner and map
    step_budget: int  #: environment steps per run, both learners
    test_episodes: int  #: test episodes on the training map
    cross_episodes: int  #: test episodes on each other map
    jitter: float  #: start-pose jitter of test episodes, px
    max_steps: int  #: steps per episode / per generation
    neat_pop: int  #: NEAT population size
    neat_max_generations: int  #: NEAT generation cap (the budget usually stops it first)
    q_episodes: int  #: Q-learning episode cap (the budget usually stops it first)
    q_decay_fraction: (
        float  #: Q's epsilon and alpha reach their floors at this fraction of step_budget
    )
    neat_fitness: str = "progress"  #: NEAT fitness (``study.neat_fitness``)
    q_reward: str = "progress"  #: Q-learning reward (``sim.rewards``)
    #: laps of a test episode (``study.measures``) and of the progress fitness
    laps: int = DEFAULT_LAPS
    #: held-out start poses that choose both final agents
    validation_episodes: int = VALIDATION_EPISODES
    curve_points: int = 9  #: budget points where the agents are tested (log-spaced, study.anytime)
    curve_first: float = 0.01  #: the first budget point, as a fraction of step_budget
    curve_episodes: int = CURVE_EPISODES  #: test episodes per training track at each budget point
    # the learners' most influential hyper-parameters (study sensitivity varies them); the
    # defaults are the study's Tables I and II
    q_decay_over: str = "budget"  #: q_decay_fraction of "budget" (env steps) or of "episodes"
    q_epsilon_start: float = 0.8  #: Q's exploration rate at the start (Table I)
    q_epsilon_end: float = 0.001  #: Q's exploration floor (Table I)
    q_alpha_start: float = 0.8  #: Q's learning rate at the start (Table I)
    q_alpha_end: float = 0.4  #: Q's learning-rate floor (Table I)
    neat_node_prob: float = 0.2  #: NEAT's node add and node delete probabilities (Table II)
    neat_conn_prob: float = 0.5  #: NEAT's connection add and delete probabilities (Table II)
    #: car actions (sim.ACTION_SETS): "study" (the six STUDY_ACTIONS), "three" (THREE_ACTIONS),
    #: "study_in_place" / "three_in_place" (pure turns on the spot: sim.actions.in_place)
    actions: str = "study"


COMPARE_BOUNDS = {
    "seeds": Bounds(1),
    "step_budget": Bounds(1),
    "test_episodes": Bounds(1),
    "cross_episodes": Bounds(1),
    "jitter": Bounds(0),
    "max_steps": Bounds(1),
    "neat_pop": Bounds(2),  # the INI's elitism 2 and min_species_size 2 need at least 2
    "neat_max_generations": Bounds(1),
    "q_episodes": Bounds(1),
    "q_decay_fraction": Bounds(0, 1, low_open=True),
    "laps": Bounds(1),
    "validation_episodes": Bounds(1),
    "q_epsilon_start": Bounds(0, 1),
    "q_epsilon_end": Bounds(0, 1, low_open=True),  # the exponential decay needs a floor > 0
    "q_alpha_start": Bounds(0, 1, low_open=True),
    "q_alpha_end": Bounds(0, 1, low_open=True),
    "neat_node_prob": Bounds(0, 1),
    "neat_conn_prob": Bounds(0, 1),
}
"""The allowed range of each numeric ``ComparePreset`` field a file may set (a field not
named here is checked for its type only)."""


def compare_preset_from_table(
    table: Mapping[str, Any], source: str, base: ComparePreset | None = None
) -> ComparePreset:
    """A ``ComparePreset`` from a flat table of its fields (a parsed TOML file), each key
    checked against the field's type and ``COMPARE_BOUNDS``; keys left out keep ``base``'s
    value, or the field's default.

    Raises:
        ConfigFileError: naming ``source`` and the key (unknown, wrong type, out of range), or
            the fields that have no value at all.
    """
    values = convert_table(table, field_hints(ComparePreset), source, COMPARE_BOUNDS)
    if base is not None:
        return replace(base, **values)
    missing = [f.name for f in fields(ComparePreset) if f.name not in values
               and f.default is MISSING and f.default_factory is MISSING]  # fmt: skip
    if missing:
        raise ConfigFileError(f"{source}: missing key(s) {', '.join(missing)}")
    return ComparePreset(**values)


def load_compare_preset(path: str | Path) -> ComparePreset:
    """The ``ComparePreset`` a TOML preset file defines (``study/presets/<name>.toml``)."""
    return compare_preset_from_table(read_toml(path), str(path))


COMPARE_PRESETS = {name: load_compare_preset(PRESETS_DIR / f"{name}.toml") for name in PRESET_NAMES}
"""The comparison's presets by name, read from ``quick.toml`` and ``paper.toml`` beside this
module (their one definition)."""


def learners_of(keys) -> tuple[str, ...]:
    """The learners a change of ``keys`` touches: ``q_*`` keys Q-learning's, ``neat_*``
    NEAT's, and any other key (budgets, tests, the action set) both."""
    touched: set[str] = set()
    for key in keys:
        if key.startswith("q_"):
            touched.add("qlearn")
        elif key.startswith("neat_"):
            touched.add("neat")
        else:
            touched |= {"qlearn", "neat"}
    return tuple(learner for learner in ("qlearn", "neat") if learner in touched)
