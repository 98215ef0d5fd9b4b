"""``RaceEnv``: one car on one track, with the Gymnasium API shape (no dependency on gymnasium).

The loop is plain Python on floats: one car at a time is what tabular Q-learning needs, and
per-call numpy overhead would dominate a one-car step. ``BatchRace`` is its numpy twin for many
cars; tests hold the two to the same trajectories, bit for bit.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from sim.actions import STUDY_ACTIONS, Action, check_action
from sim.car import Car, CarParams, apply_action, move
from sim.course import Course
from sim.errors import TrackError
from sim.progress import crosses_segment, in_checkpoint
from sim.radar import RadarTable
from sim.rewards import REWARDS
from sim.spaces import Discrete
from sim.track import Track, load_track


def resolve_reward(reward: str | Callable) -> Callable:
    """A reward function by name (``"study"``, ``"tutorial_copy"``) or a callable
    ``f(checkpoints, laps, crashed, distance) -> float``."""
    if callable(reward):
        return reward
    try:
        return REWARDS[reward]
    except KeyError:
        raise ValueError(f"unknown reward {reward!r}; known: {', '.join(REWARDS)}") from None


def check_seed(seed) -> int | None:
    """Seeds are None or non-negative integers; anything else is a clear error."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise TypeError(f"seed must be None or a non-negative int, got {seed!r}")
    return int(seed)


def as_track(track: Track | str) -> Track:
    return track if isinstance(track, Track) else load_track(track)


def check_start_pose(track: Track, params: CarParams, crash_table: np.ndarray) -> None:
    """A start pose must leave the whole car on the road: none of its corners on a wall."""
    s = track.start
    k = (s.angle % 360) // params.turn_step
    if crash_table[k, math.floor(s.y), math.floor(s.x)]:
        where = track.json_path or track.image_path
        raise TrackError(
            f"{where}: at the start pose ({s.x}, {s.y}, {s.angle}) a corner of the "
            f"{params.size} px car is on a wall; move the start away from the edge"
        )


class RaceEnv:
    """A car that learns to drive around an image track.

    ## Description
    The study's simulator: a top-down car on a track drawn as an image, whose edge (pixels of
    the track's wall colour) ends the episode on contact. The car turns in 15-degree steps and
    drives at a speed of at least 10 px per step, changed in steps of 2, up to
    ``CarParams.max_speed`` (20 by default; the study names no upper limit).

    ## Action Space
    ``Discrete(len(actions))``. The default is the study's six actions: 0 speed up, 1 turn left,
    2 turn right, 3 slow down, 4 turn left + speed up, 5 turn right + speed up
    (``sim.actions.STUDY_ACTIONS``). The study's Q-table shape names 3 actions while its list
    has 6; ``sim.actions.THREE_ACTIONS`` (left, straight, right) is the 3-action reading.

    ## Observation Space
    ``Box(0, radar_range, (5,), float32)``: the five radar readings in px.

    | index | radar (relative to heading) | min | max |
    |-------|-----------------------------|-----|-----|
    | 0     | -90 deg (right)             | 0   | 300 |
    | 1     | -45 deg                     | 0   | 300 |
    | 2     | 0 deg (ahead)               | 0   | 300 |
    | 3     | +45 deg                     | 0   | 300 |
    | 4     | +90 deg (left)              | 0   | 300 |

    ## Rewards
    The study's Q-learning reward (``sim.rewards.study_reward``): +10 for each checkpoint
    reached in order, +50 for crossing the finish line after the last checkpoint, and
    -1000 + distance/10 on a crash. ``reward="tutorial_copy"`` or any callable
    ``f(checkpoints, laps, crashed, distance)`` replaces it.

    ## Starting State
    The track's start pose, at the minimum speed. ``reset(options={"pose": (x, y, angle)})``
    starts elsewhere.

    ## Episode End
    Terminated when a corner of the car touches a wall pixel or leaves the map (a crash);
    truncated after ``max_steps`` steps (2000 by default, the study's).

    ## Arguments
    ``track`` (a Track or a bundled map's name), ``actions``, ``params`` (``CarParams``),
    ``max_steps``, ``reward``, ``render_mode`` (None, "human" or "rgb_array").

    ``info`` holds distance, speed, angle, x, y (centre), checkpoints (reached so far),
    next_checkpoint, laps, steps and crashed.

    Implements: the study, "Simulator", "Car Configuration" and Q-Learning "Reward".
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 60}

    def __init__(
        self,
        track: Track | str,
        *,
        actions: Sequence[Action] = STUDY_ACTIONS,
        params: CarParams | None = None,
        max_steps: int = 2000,
        reward: str | Callable = "study",
        render_mode: str | None = None,
        radar_table: RadarTable | None = None,
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None, 'human' or 'rgb_array', got {render_mode!r}"
            )
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive int, got {max_steps!r}")
        self.track = as_track(track)
        self.actions = tuple(actions)
        course = Course.build(self.track, params, radar_table)
        self.params, self.kinematics = course.params, course.kinematics
        self.crash_table, self.radar = course.crash_table, course.radar
        check_start_pose(self.track, self.params, self.crash_table)
        self.max_steps = max_steps
        self.reward_fn = resolve_reward(reward)
        self.render_mode = render_mode
        self.action_space = Discrete(len(self.actions))
        self.observation_space = course.observation_space()
        self.np_random = np.random.default_rng()
        self._size = (self.track.width, self.track.height)
        self._renderer = None
        self.car: Car | None = None
        self.trail: list[tuple[float, float]] = []

    # -- the Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = check_seed(seed)
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
            self.action_space.seed(seed)
            self.observation_space.seed(seed)
        pose = (options or {}).get("pose")
        start = self.track.start
        x, y, angle = pose if pose is not None else (start.x, start.y, start.angle)
        if int(angle) % self.params.turn_step:
            raise ValueError(f"pose angle {angle} is not a multiple of {self.params.turn_step}")
        if not (0 <= x < self.track.width and 0 <= y < self.track.height):
            raise ValueError(
                f"pose ({x}, {y}) is off the {self.track.width} x {self.track.height} map"
            )
        self.car = Car.at(float(x), float(y), int(angle), self.params)
        self.steps = 0
        self.next_checkpoint = 0
        self.checkpoints = 0
        self.laps = 0
        self.sense(self.car.center)
        self.trail = [self.car.center]
        if self.render_mode == "human":
            self.render()
        return self._obs(), self._info()

    def step(self, action):
        if self.car is None:
            raise RuntimeError("call reset() before step()")
        if not self.car.alive:
            raise RuntimeError("the car has crashed: call reset() before stepping again")
        act = self._action(action)
        car = self.car
        before = car.center
        apply_action(car, act, self.params)
        move(car, self.kinematics.dirs[car.angle // self.params.turn_step], *self._size)
        self.steps += 1
        after = car.center
        self.sense(after)
        self.trail.append(after)
        crashed = not car.alive
        gained_cp, gained_lap = (0, 0) if crashed else self._progress(before, after)
        reward = float(self.reward_fn(gained_cp, gained_lap, crashed, car.distance))
        terminated = crashed
        truncated = (not terminated) and self.steps >= self.max_steps
        if self.render_mode == "human":
            self.render()
        return self._obs(), reward, terminated, truncated, self._info()

    def render(self):
        if self.render_mode is None:
            return None
        from sim.render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.track, self.params, window=self.render_mode == "human")
        frame = self._renderer.draw(
            [self.car],
            trail=self.trail,
            hud=self.hud_text(),
            next_checkpoint=self.next_checkpoint,
            fps=self.metadata["render_fps"],
            as_array=self.render_mode == "rgb_array",
        )
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- the mechanics -----------------------------------------------------------------------
    @property
    def crashed(self) -> bool:
        return not self.car.alive

    def sense(self, center: tuple[float, float]) -> None:
        """After a move: the crash test and the radars, both read at the car's centre."""
        self.car.alive = not self.is_crashed(center)
        self.read_radars(center)

    def is_crashed(self, center: tuple[float, float] | None = None) -> bool:
        """A crash: any corner of the car on a wall pixel or off the map (``sim.footprint``)."""
        cx, cy = center or self.car.center
        k = self.car.angle // self.params.turn_step
        return bool(self.crash_table[k, math.floor(cy), math.floor(cx)])

    def read_radars(self, center: tuple[float, float] | None = None) -> None:
        cx, cy = center or self.car.center
        dirs = self.kinematics.radar_dirs[self.car.angle // self.params.turn_step]
        self.car.radar = self.radar.read_all(cx, cy, dirs)

    def _progress(self, before, after) -> tuple[int, int]:
        """Checkpoints and laps gained on the path ``before -> after``."""
        cps = self.track.checkpoints
        gained_cp = gained_lap = 0
        if self.next_checkpoint < len(cps):
            cp = cps[self.next_checkpoint]
            if in_checkpoint(after[0], after[1], cp.x, cp.y, cp.radius):
                self.next_checkpoint += 1
                self.checkpoints += 1
                gained_cp = 1
        if self.next_checkpoint == len(cps):
            p, q = self.track.finish_line
            if crosses_segment(before[0], before[1], after[0], after[1], p, q):
                self.laps += 1
                self.next_checkpoint = 0
                gained_lap = 1
        return gained_cp, gained_lap

    def _action(self, action) -> Action:
        return self.actions[check_action(action, self.actions)]

    def _obs(self) -> np.ndarray:
        return np.array(self.car.radar, dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        cx, cy = self.car.center
        return {
            "distance": float(self.car.distance),
            "speed": int(self.car.speed),
            "angle": int(self.car.angle),
            "x": cx,
            "y": cy,
            "checkpoints": self.checkpoints,
            "next_checkpoint": self.next_checkpoint,
            "laps": self.laps,
            "steps": self.steps,
            "crashed": self.crashed,
        }

    def hud_text(self) -> str:
        c = self.car
        return (
            f"{self.track.name}  step {self.steps}  speed {c.speed}  dist {c.distance:.0f}  "
            f"cp {self.checkpoints}  laps {self.laps}" + ("  CRASHED" if self.crashed else "")
        )

    @property
    def unwrapped(self) -> RaceEnv:
        return self
