"""Rewards: what one step of driving is worth to a learner.

Every reward is a function ``f(checkpoints, laps, crashed, distance, progress)`` of what the
step gained: checkpoints and laps reached (0 or 1), whether it crashed, the distance driven so
far (px) and the step's signed centre-line progress (px, see ``sim.laps``). Each works on floats
and on numpy arrays alike.

* ``study_reward``: the study's Q-learning reward, exactly as its text gives it: +10 for each
  checkpoint reached, +50 for crossing the finish line, and on a crash -1000 + distance / 10
  (the distance driven so far softens the penalty of a car that got far). Every other step is
  worth 0.
* ``tutorial_copy_reward``: the reward of the Q-learning copy of the tutorial simulator the
  study's simulator comes from: distance / 10 per checkpoint and +50 per lap, with the same crash
  penalty.
* ``flat_crash_reward``: the study's reward with a flat -1000 on a crash (the distance term
  turns the study's penalty positive after 10,000 px).
* ``progress_reward``: the step's signed progress along the centre line (px), -1000 on a crash:
  a dense signal that pays driving forwards and charges driving backwards or circling.

Implements: the study, Q-Learning "Reward" (``study_reward``), and our alternatives.
"""

from __future__ import annotations

import numpy as np

CHECKPOINT_REWARD = 10.0
FINISH_REWARD = 50.0
CRASH_PENALTY = -1000.0


def study_reward(checkpoints, laps, crashed, distance, progress=0.0):
    """+10 per checkpoint, +50 per finish, -1000 + distance/10 on a crash (then nothing else)."""
    gained = CHECKPOINT_REWARD * checkpoints + FINISH_REWARD * laps
    return np.where(crashed, CRASH_PENALTY + distance / 10.0, gained)


def tutorial_copy_reward(checkpoints, laps, crashed, distance, progress=0.0):
    """distance/10 per checkpoint, +50 per lap, -1000 + distance/10 on a crash."""
    gained = (distance / 10.0) * checkpoints + FINISH_REWARD * laps
    return np.where(crashed, CRASH_PENALTY + distance / 10.0, gained)


def flat_crash_reward(checkpoints, laps, crashed, distance, progress=0.0):
    """+10 per checkpoint, +50 per finish, a flat -1000 on a crash."""
    gained = CHECKPOINT_REWARD * checkpoints + FINISH_REWARD * laps
    return np.where(crashed, CRASH_PENALTY, gained)


def progress_reward(checkpoints, laps, crashed, distance, progress=0.0):
    """The step's signed centre-line progress in px; -1000 on a crash."""
    return np.where(crashed, CRASH_PENALTY, progress)


REWARDS = {
    "study": study_reward,
    "tutorial_copy": tutorial_copy_reward,
    "flat_crash": flat_crash_reward,
    "progress": progress_reward,
}
