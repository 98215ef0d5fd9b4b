"""Simple hand-written drivers used by simulator tests (no learning involved)."""

import numpy as np


def follow_walls(obs: np.ndarray) -> np.ndarray:
    """Steer toward the side with more room; slow down when the road ahead is short.

    Works on one observation (5,) or a batch (n, 5); returns action indices.
    """
    obs = np.atleast_2d(obs)
    right, front_right, front, front_left, left = obs.T
    action = np.where(front > 150, 0, 3)
    action = np.where(front_left > front_right + 30, 1, action)
    action = np.where(front_right > front_left + 30, 2, action)
    action = np.where(front < 70, np.where(left > right, 1, 2), action)
    return action.astype(np.int64)
