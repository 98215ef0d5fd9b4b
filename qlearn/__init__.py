"""qlearn: tabular Q-learning written from scratch (numpy only), as in the study's Q-learning part.

- ``Discretizer``: continuous observations -> tuples of bucket indices (the table's state).
- ``QLearner``: the Q-table, epsilon-greedy ``act``, ``greedy``, the Q-learning ``update`` and a
  fused ``step_update`` (the fast path, ``qlearn.fast``); ``save`` / ``load`` as .npz.
- ``BatchQLearner``: K independent learners in one array, bit for bit K ``QLearner``s;
  ``train_batch`` runs them in lockstep on a vector env (Gymnasium same-step autoreset).
- ``ExponentialDecay``, ``LinearDecay``, ``Constant``: epsilon and alpha schedules per episode;
  ``StepDecay``: the same decay by environment steps.
- ``QConfig``: the hyperparameters, defaults = the study's Table I (``QConfig.paper()``).
- ``train`` / ``evaluate``: loops over any env with the Gymnasium reset/step API -> ``History``.
- ``qlearn.mdp``: small MDPs with exactly known Q* (chain, cliff gridworld, random MDP), and
  ``TabularEnv`` / ``TabularVectorEnv`` to run them.

The study's eq. (1), Q(s, a) = r + gamma * max_a' Q(s', a'), is the update with alpha = 1;
see ``qlearn.learner``.
"""

from qlearn.batch import BatchQLearner
from qlearn.batch_loop import train_batch
from qlearn.config import QConfig
from qlearn.discretize import Discretizer
from qlearn.errors import (
    ActionError,
    ObservationError,
    QConfigError,
    QLearnError,
    QTableFileError,
    RewardError,
    ScheduleError,
    StateError,
)
from qlearn.history import EpisodeRecord, History
from qlearn.learner import QLearner
from qlearn.loop import as_state, evaluate, print_progress, train
from qlearn.schedules import Constant, ExponentialDecay, LinearDecay, Schedule, StepDecay

__all__ = [
    "ActionError",
    "BatchQLearner",
    "Constant",
    "Discretizer",
    "EpisodeRecord",
    "ExponentialDecay",
    "History",
    "LinearDecay",
    "ObservationError",
    "QConfig",
    "QConfigError",
    "QLearnError",
    "QLearner",
    "QTableFileError",
    "RewardError",
    "Schedule",
    "ScheduleError",
    "StateError",
    "StepDecay",
    "as_state",
    "evaluate",
    "print_progress",
    "train",
    "train_batch",
]
