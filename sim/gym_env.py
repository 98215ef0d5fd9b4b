"""``GymRaceEnv``: ``RaceEnv`` as a real ``gymnasium.Env`` (this module imports gymnasium).

Import it only where gymnasium is installed (the ``test`` extra); ``sim`` itself never does.
``sim.make_gym_env`` builds one, and ``sim.register_gym_env()`` registers the id
``"RaceEnv-v0"`` so that ``gymnasium.make("RaceEnv-v0", track="map1_loop")`` works too.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sim.env import RaceEnv

ENV_ID = "RaceEnv-v0"


class GymRaceEnv(gym.Env):
    """A ``gymnasium.Env`` around ``sim.RaceEnv`` (see its documentation for the rules)."""

    metadata = dict(RaceEnv.metadata)

    def __init__(self, track="map1_loop", render_mode: str | None = None, **kwargs):
        self.race = RaceEnv(track, render_mode=render_mode, **kwargs)
        self.render_mode = render_mode
        box = self.race.observation_space
        self.action_space = gym.spaces.Discrete(self.race.action_space.n)
        self.observation_space = gym.spaces.Box(
            low=box.low, high=box.high, shape=box.shape, dtype=np.float32
        )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        return self.race.reset(seed=seed, options=options)

    def step(self, action):
        return self.race.step(action)

    def render(self):
        return self.race.render()

    def close(self):
        self.race.close()


GymRaceEnv.__doc__ = (GymRaceEnv.__doc__ or "") + "\n\n" + (RaceEnv.__doc__ or "")


def register_gym_env(max_episode_steps: int | None = None) -> str:
    """Register ``RaceEnv-v0`` with gymnasium (idempotent); returns the id.

    The env truncates at its own ``max_steps`` (2000), so no TimeLimit wrapper is needed.
    """
    if ENV_ID not in gym.registry:
        gym.register(
            id=ENV_ID, entry_point="sim.gym_env:GymRaceEnv", max_episode_steps=max_episode_steps
        )
    return ENV_ID
