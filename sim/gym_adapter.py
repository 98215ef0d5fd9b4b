"""The optional door to gymnasium: ``make_gym_env`` and ``register_gym_env``.

``sim`` itself never imports gymnasium; these functions import ``sim.gym_env`` (which does)
only when called, and say which extra to install when gymnasium is missing.
"""

from __future__ import annotations

_MISSING = (
    "{what} needs gymnasium: pip install 'neat-vs-qlearning[test]' (or pip install gymnasium)"
)


def _gym_env_module(what: str):
    try:
        import gymnasium  # noqa: F401
    except ImportError as exc:
        raise ImportError(_MISSING.format(what=what)) from exc
    from sim import gym_env

    return gym_env


def make_gym_env(track, **kwargs):
    """A ``gymnasium.Env`` wrapping ``RaceEnv(track, **kwargs)``, with gymnasium spaces.

    Raises:
        ImportError: when gymnasium is not installed, naming the extra that installs it.
    """
    return _gym_env_module("make_gym_env").GymRaceEnv(track, **kwargs)


def register_gym_env() -> str:
    """Register ``"RaceEnv-v0"`` so ``gymnasium.make("RaceEnv-v0", track=...)`` works."""
    return _gym_env_module("register_gym_env").register_gym_env()
