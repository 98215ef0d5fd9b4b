"""A hand-written driver: no learning, just a rule on the radars.

It gives the simulator a demo (``python -m sim``), its benchmarks cars that stay on the road,
and the study a baseline any learned agent should beat.
"""

from __future__ import annotations

import numpy as np


def follow_walls(obs: np.ndarray) -> np.ndarray:
    """Steer toward the side with more room; slow down when the road ahead is short.

    Actions are those of ``sim.actions.STUDY_ACTIONS`` (0 speed up, 1 left, 2 right, 3 slow
    down): drive it on a car of those (a study of another action set keeps it on these, a
    fixed yardstick). Works on one observation of shape (5,) or a batch (n, 5); returns an
    int64 array of shape (n,).
    """
    obs = np.atleast_2d(obs)
    right, front_right, front, front_left, left = obs.T
    action = np.where(front > 150, 0, 3)
    action = np.where(front_left > front_right + 30, 1, action)
    action = np.where(front_right > front_left + 30, 2, action)
    action = np.where(front < 70, np.where(left > right, 1, 2), action)
    return action.astype(np.int64)
