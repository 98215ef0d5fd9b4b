"""An optional adapter that makes ``RaceEnv`` a real ``gymnasium.Env``.

``sim`` itself never imports gymnasium; ``make_gym_env`` does, and only when called.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def make_gym_env(track, **kwargs):
    """A ``gymnasium.Env`` wrapping ``RaceEnv(track, **kwargs)``, with gymnasium spaces.

    Raises:
        ImportError: when gymnasium is not installed, naming the extra that installs it.
    """
    try:
        import gymnasium as gym
    except ImportError as exc:
        raise ImportError(
            "make_gym_env needs gymnasium: pip install 'neat-vs-qlearning[test]' "
            "(or pip install gymnasium)"
        ) from exc
    from sim.env import RaceEnv

    class GymRaceEnv(gym.Env):
        __doc__ = RaceEnv.__doc__
        metadata = dict(RaceEnv.metadata)

        def __init__(self, track, render_mode=None, **kw):
            self.race = RaceEnv(track, render_mode=render_mode, **kw)
            self.render_mode = render_mode
            space = self.race.observation_space
            self.action_space = gym.spaces.Discrete(space_n := self.race.action_space.n)
            self.observation_space = gym.spaces.Box(
                low=space.low, high=space.high, shape=space.shape, dtype=np.float32
            )
            self._n_actions = space_n

        def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
            super().reset(seed=seed)
            return self.race.reset(seed=seed, options=options)

        def step(self, action):
            return self.race.step(action)

        def render(self):
            return self.race.render()

        def close(self):
            self.race.close()

    return GymRaceEnv(track, **kwargs)
