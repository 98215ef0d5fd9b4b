"""The arguments both environments take (``RaceEnv`` and ``BatchRace``), checked in one
place: the reward by name or function, the seed, the lap limit, the track by name or object,
and the start pose.

Implements: Gymnasium's ``reset(seed=...)`` contract, and the study's rewards ("Q-Learning",
reward) looked up by name in ``sim.rewards``.
"""

from __future__ import annotations

import inspect
import numbers
from collections.abc import Callable

from sim.course import Course
from sim.errors import TrackError
from sim.rewards import REWARDS
from sim.track import Track
from sim.track_loading import load_track


def resolve_reward(reward: str | Callable) -> Callable:
    """A reward function by name (see ``sim.rewards.REWARDS``) or a callable
    ``f(checkpoints, laps, crashed, distance, progress) -> float``; a callable of the first
    four arguments only (the older form) is accepted and called without ``progress``."""
    if isinstance(reward, str):
        try:
            return REWARDS[reward]
        except KeyError:
            raise ValueError(f"unknown reward {reward!r}; known: {', '.join(REWARDS)}") from None
    if not callable(reward):
        raise TypeError(f"reward must be a name or a callable, got {reward!r}")
    if _positional_arity(reward) == 4:
        return lambda checkpoints, laps, crashed, distance, progress: reward(
            checkpoints, laps, crashed, distance
        )
    return reward


def _positional_arity(fn: Callable) -> int | None:
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return None
    if any(p.kind is p.VAR_POSITIONAL for p in params):
        return None
    return sum(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in params)


def check_seed(seed) -> int | None:
    """Seeds are None or non-negative integers; anything else is a clear error."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise TypeError(f"seed must be None or a non-negative int, got {seed!r}")
    return int(seed)


def check_max_laps(max_laps) -> int | None:
    if max_laps is None:
        return None
    if isinstance(max_laps, bool) or not isinstance(max_laps, int) or max_laps < 1:
        raise ValueError(f"max_laps must be None or a positive int, got {max_laps!r}")
    return max_laps


def as_track(track: Track | str) -> Track:
    return track if isinstance(track, Track) else load_track(track)


def check_start_pose(course: Course) -> None:
    """A start pose must leave the whole car on the road: none of it on a wall."""
    s = course.track.start
    if not course.is_clear(s.x, s.y, s.angle):
        where = course.track.json_path or course.track.image_path
        raise TrackError(
            f"{where}: at the start pose ({s.x}, {s.y}, {s.angle}) the "
            f"{course.params.size} px car touches a wall; move the start away from the edge"
        )
