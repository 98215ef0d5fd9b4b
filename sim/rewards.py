"""Rewards: what one step of driving is worth to a learner.

``study_reward`` is the study's Q-learning reward, exactly as its text gives it: +10 for each
checkpoint reached, +50 for crossing the finish line, and on a crash -1000 + distance / 10 (the
distance driven so far softens the penalty of a car that got far). Every other step is worth 0.

``tutorial_copy_reward`` is the reward of the Q-learning copy of the tutorial simulator that the
study's simulator comes from: it pays distance / 10 per checkpoint and +50 per lap, with the
same crash penalty. It is offered as a named alternative, not used by default.

Both work on floats and on numpy arrays alike.

Implements: the study, Q-Learning "Reward".
"""

from __future__ import annotations

CHECKPOINT_REWARD = 10.0
FINISH_REWARD = 50.0
CRASH_PENALTY = -1000.0


def _either(crashed, if_crashed, otherwise):
    """``if_crashed`` where crashed, else ``otherwise``: plain arithmetic, so it serves a bool
    and a float as fast as it serves numpy arrays."""
    return crashed * if_crashed + (1 - crashed) * otherwise


def study_reward(checkpoints, laps, crashed, distance):
    """+10 per checkpoint, +50 per finish, -1000 + distance/10 on a crash (then nothing else)."""
    progress = CHECKPOINT_REWARD * checkpoints + FINISH_REWARD * laps
    return _either(crashed, CRASH_PENALTY + distance / 10.0, progress)


def tutorial_copy_reward(checkpoints, laps, crashed, distance):
    """distance/10 per checkpoint, +50 per lap, -1000 + distance/10 on a crash."""
    progress = (distance / 10.0) * checkpoints + FINISH_REWARD * laps
    return _either(crashed, CRASH_PENALTY + distance / 10.0, progress)


REWARDS = {"study": study_reward, "tutorial_copy": tutorial_copy_reward}
