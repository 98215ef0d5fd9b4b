"""The study's presets, in one place: NEAT's INI files (beside this module), Q-learning's
``QConfig`` presets and the comparison's budgets, each as ``paper`` (the study's Tables I and
II, exactly) and ``quick`` (a small budget for a first look).

A leaf module: it imports the libraries' config classes and nothing else of ``study``.

Implements: the study, Table I (Q-learning) and Table II (NEAT).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from qlearn import QConfig
from sim import MAX_STEPS

# -- NEAT (Table II): the INI files next to this module ----------------------------------------
PRESETS_DIR = Path(__file__).resolve().parent
NEAT_PRESETS = {"paper": "neat_paper.ini", "quick": "neat_quick.ini"}
NEAT_GENERATIONS = {"paper": 100, "quick": 20}


def preset_config_path(preset: str) -> Path:
    """The INI file of a NEAT preset (``paper``: Table II; ``quick``: a smaller population)."""
    if preset not in NEAT_PRESETS:
        raise ValueError(f"unknown NEAT preset {preset!r}; known: {', '.join(NEAT_PRESETS)}")
    return PRESETS_DIR / NEAT_PRESETS[preset]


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
    """The budgets of one comparison (a CleanRL-style table of visible settings)."""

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
    laps: int = 3  #: laps of a test episode (``study.measures``) and of the progress fitness
    validation_episodes: int = 5  #: held-out start poses that choose both final agents
    curve_points: int = 9  #: budget points where the agents are tested (log-spaced, study.anytime)
    curve_first: float = 0.01  #: the first budget point, as a fraction of step_budget
    curve_episodes: int = 3  #: test episodes per training track at each budget point


COMPARE_PRESETS = {
    "quick": ComparePreset(
        seeds=10, step_budget=300_000, test_episodes=10, cross_episodes=3, jitter=10.0,
        max_steps=MAX_STEPS, neat_pop=50, neat_max_generations=200, q_episodes=3000,
        q_decay_fraction=0.1,
    ),
    "paper": ComparePreset(
        seeds=10, step_budget=20_000_000, test_episodes=100, cross_episodes=10, jitter=10.0,
        max_steps=MAX_STEPS, neat_pop=200, neat_max_generations=100, q_episodes=30_000,
        q_decay_fraction=0.5, neat_fitness="study", q_reward="study",
    ),
}  # fmt: skip
