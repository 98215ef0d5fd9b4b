"""Saved agents, whatever learned them: a NEAT genome (.json) or a Q-table (.npz).

``load_agent(path)`` returns an ``Agent`` whose ``act(obs)`` drives one car, so ``play``,
``compare`` and the cross-map tests treat both learners alike. An agent carries the action set
its indices are of (``Agent.actions``: ``sim.actions.ACTION_SETS``), which the car it drives
is built with.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim.actions import ACTION_SETS, STUDY_ACTIONS, Action


class AgentFileError(ValueError):
    """An agent file that is missing, corrupt, or of a kind we cannot drive with."""


@dataclass
class Agent:
    """A policy: ``act_batch(obs (n, 5)) -> actions (n,)`` drives n cars at once, each
    independently; ``act(obs)`` drives one. Its actions are indices of ``actions``."""

    kind: str  # "neat", "qlearn" or "baseline"
    path: Path
    batch_policy: Any
    actions: tuple[Action, ...] = STUDY_ACTIONS

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return self.batch_policy(np.atleast_2d(obs))

    def act(self, obs: np.ndarray) -> int:
        return int(self.batch_policy(np.atleast_2d(obs))[0])


def neat_agent(
    genome, config, path: Path = Path("<memory>"), actions: tuple[Action, ...] = STUDY_ACTIONS
) -> Agent:
    """A genome's network as an agent driving ``actions`` (one output each, argmax)."""
    from study.neat_fitness import genome_batch_policy

    return Agent("neat", path, genome_batch_policy(genome, config), tuple(actions))


def q_agent(
    learner, path: Path = Path("<memory>"), actions: tuple[Action, ...] = STUDY_ACTIONS
) -> Agent:
    """The greedy policy of a Q-table (the lowest-index best action, as ``QLearner.greedy``)
    over ``actions``.

    Radar readings become states by the learner's own Discretizer (saved with its table);
    a learner without one gets the study's radar state (``study.q_state.STUDY_STATE``).
    """
    from study.q_state import STUDY_STATE

    discretizer = learner.discretizer
    if discretizer is None:
        discretizer = STUDY_STATE.discretizer()
    q = learner.q

    def act(obs: np.ndarray) -> np.ndarray:
        states = discretizer.transform(obs)
        return np.argmax(q[tuple(states.T)], axis=1)

    return Agent("qlearn", path, act, tuple(actions))


def wall_follower_agent() -> Agent:
    """The hand-written yardstick ``sim.baselines.follow_walls`` as an agent: it drives the
    study's six actions (``STUDY_ACTIONS``) whatever set the learners drive, a fixed yardstick."""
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


ACTION_SET_KEY = "action_set"
"""The key of a saved Q-table's action-set name (``sim.actions.ACTION_SETS``) in its metadata
(``study.q_run.start_learner`` records it)."""


def saved_action_set(
    n_actions: int, source: str, name: str | None = None, action_names=None
) -> tuple[Action, ...]:
    """The action set a saved agent drives: the set its file names (``name``), else the named
    set (``ACTION_SETS``) whose action names are ``action_names``, else the one of
    ``n_actions`` actions (an agent saved before the sets had names: the study's six).

    Raises:
        AgentFileError: no known set fits, or the set named has another number of actions.
    """
    if name is not None and name not in ACTION_SETS:
        raise AgentFileError(f"{source}: unknown action set {name!r}; known: "
                             f"{', '.join(ACTION_SETS)}")  # fmt: skip
    if name is not None:
        found = ACTION_SETS[name]
    elif action_names:
        names = list(action_names)
        found = next((v for v in ACTION_SETS.values() if [a.name for a in v] == names), None)
    else:
        found = next((v for v in ACTION_SETS.values() if len(v) == n_actions), None)
    if found is None or len(found) != n_actions:
        known = ", ".join(f"{k} ({len(v)})" for k, v in ACTION_SETS.items())
        raise AgentFileError(
            f"{source}: {n_actions} actions{f' ({name})' if name else ''} are no action set the "
            f"car drives; it drives {known}"
        )
    return found


def _load_q(path: Path) -> Agent:
    """A saved Q-table as an agent; its radar state is the one recorded with it (a table
    written before the state left ``QConfig`` records it in its qconfig:
    ``study.q_state.recorded_state``), its action set the one it names (``saved_action_set``)."""
    from qlearn import QLearner
    from study.q_state import recorded_state

    try:
        learner = QLearner.load(path)
        state = recorded_state(learner.metadata, str(path))
    except (ValueError, OSError) as exc:  # every qlearn error is a ValueError
        raise AgentFileError(f"{path}: not a readable Q-table: {exc}") from exc
    shape = state.state_shape
    if tuple(learner.state_shape) != shape:
        raise AgentFileError(
            f"{path}: a Q-table of shape {tuple(learner.state_shape)} x {learner.n_actions} "
            f"actions cannot drive the car; it needs {shape} x its actions"
        )
    actions = saved_action_set(learner.n_actions, str(path),
                               (learner.metadata or {}).get(ACTION_SET_KEY),
                               learner.action_names)  # fmt: skip
    if learner.discretizer is None:
        learner.discretizer = state.discretizer()
    return q_agent(learner, path, actions)


def _recorded_action_set(summary: Path) -> str | None:
    """The action set a NEAT run's ``summary.json`` names (``study.neat_run``), or None: no
    summary beside the genome, or one written before runs named their set.

    Raises:
        AgentFileError: the summary is not a JSON object.
    """
    if not summary.is_file():
        return None
    try:
        data = json.loads(summary.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise AgentFileError(f"{summary}: not a readable run summary: {exc}") from exc
    if not isinstance(data, dict):
        raise AgentFileError(f"{summary}: a run summary is a JSON object")
    return data.get(ACTION_SET_KEY)


def _load_genome(path: Path) -> Agent:
    """A saved genome as an agent, with the NEAT config beside it (``config.ini``; else the
    paper preset's), whose outputs are its actions (``saved_action_set``)."""
    from neatlite.config import Config
    from neatlite.genome import Genome
    from study.presets import preset_neat_config

    config_path = path.with_name("config.ini")
    config = Config.from_file(config_path) if config_path.is_file() else preset_neat_config("paper")
    name = _recorded_action_set(path.with_name("summary.json"))
    actions = saved_action_set(config.genome_config.num_outputs, str(path), name)
    try:
        genome = Genome.load(path, config)  # with the config: checks the genome's inputs/outputs
    except (ValueError, OSError, KeyError, json.JSONDecodeError) as exc:
        raise AgentFileError(f"{path}: not a NEAT genome that can drive the car: {exc}") from exc
    return neat_agent(genome, config, path, actions)
