"""Saved agents, whatever learned them: a NEAT genome (.json) or a Q-table (.npz).

``load_agent(path)`` returns an ``Agent`` whose ``act(obs)`` drives one car, so ``play``,
``compare`` and the cross-map tests treat both learners alike.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim.actions import STUDY_ACTIONS


class AgentFileError(ValueError):
    """An agent file that is missing, corrupt, or of a kind we cannot drive with."""


@dataclass
class Agent:
    """A policy: ``act_batch(obs (n, 5)) -> actions (n,)`` drives n cars at once, each
    independently; ``act(obs)`` drives one."""

    kind: str  # "neat", "qlearn" or "baseline"
    path: Path
    batch_policy: Any

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return self.batch_policy(np.atleast_2d(obs))

    def act(self, obs: np.ndarray) -> int:
        return int(self.batch_policy(np.atleast_2d(obs))[0])


def neat_agent(genome, config, path: Path = Path("<memory>")) -> Agent:
    from study.neat_fitness import genome_batch_policy

    return Agent("neat", path, genome_batch_policy(genome, config))


def q_agent(learner, cfg=None, path: Path = Path("<memory>")) -> Agent:
    """The greedy policy of a Q-table (the lowest-index best action, as ``QLearner.greedy``).

    Radar readings become states by the learner's own Discretizer (saved with its table);
    a learner without one gets the study's radar state (``study.q_state``), or the one the
    deprecated radar fields of ``cfg`` (a ``QConfig``) name.
    """
    from study.q_state import RadarState

    discretizer = learner.discretizer
    if discretizer is None:
        discretizer = RadarState.for_config(cfg).discretizer()
    q = learner.q

    def act(obs: np.ndarray) -> np.ndarray:
        states = discretizer.transform(obs)
        return np.argmax(q[tuple(states.T)], axis=1)

    return Agent("qlearn", path, act)


def wall_follower_agent() -> Agent:
    """The hand-written yardstick ``sim.baselines.follow_walls`` as an agent."""
    from sim.baselines import follow_walls

    return Agent("baseline", Path("sim/baselines.py"), follow_walls)


def load_agent(path: str | Path) -> Agent:
    """Load a genome JSON written by ``study neat`` or a Q-table .npz written by ``study qlearn``.

    A run folder is accepted too: its ``best_genome.json`` or ``qtable.npz`` is used.

    Raises:
        AgentFileError: the file is missing, corrupt, or neither kind.
    """
    path = Path(path)
    if path.is_dir():
        for name in ("best_genome.json", "qtable.npz"):
            if (path / name).is_file():
                return load_agent(path / name)
        raise AgentFileError(f"{path}: a run folder needs best_genome.json or qtable.npz")
    if not path.is_file():
        raise AgentFileError(f"agent file {path} does not exist")
    if path.suffix == ".npz":
        return _load_q(path)
    if path.suffix == ".json":
        return _load_genome(path)
    raise AgentFileError(f"{path}: unknown agent file type; expected .json (NEAT) or .npz (Q)")


def _load_q(path: Path) -> Agent:
    """A saved Q-table as an agent; its radar state is the one recorded with it (a table
    written before the state left ``QConfig`` records it in its qconfig:
    ``study.q_state.recorded_state``)."""
    from qlearn import QLearner
    from study.q_state import recorded_state

    try:
        learner = QLearner.load(path)
        state = recorded_state(learner.metadata, str(path))
    except (ValueError, OSError) as exc:  # every qlearn error is a ValueError
        raise AgentFileError(f"{path}: not a readable Q-table: {exc}") from exc
    shape = state.state_shape
    if tuple(learner.state_shape) != shape or learner.n_actions != len(STUDY_ACTIONS):
        raise AgentFileError(
            f"{path}: a Q-table of shape {tuple(learner.state_shape)} x {learner.n_actions} "
            f"actions cannot drive the car; it needs {shape} x {len(STUDY_ACTIONS)}"
        )
    if learner.discretizer is None:
        learner.discretizer = state.discretizer()
    return q_agent(learner, None, path)


def _load_genome(path: Path) -> Agent:
    from neatlite.config import Config
    from neatlite.genome import Genome
    from study.presets import preset_config_path

    config_path = path.with_name("config.ini")
    config = Config.from_file(config_path if config_path.is_file() else preset_config_path("paper"))
    try:
        genome = Genome.load(path, config)  # with the config: checks the genome's inputs/outputs
    except (ValueError, OSError, KeyError, json.JSONDecodeError) as exc:
        raise AgentFileError(f"{path}: not a NEAT genome that can drive the car: {exc}") from exc
    return neat_agent(genome, config, path)
