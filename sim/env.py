"""``RaceEnv``: one car on one track, with the Gymnasium API shape (no dependency on gymnasium).

The loop is plain Python on floats: one car at a time is what tabular Q-learning needs, and
per-call numpy overhead would dominate a one-car step. ``BatchRace`` is its numpy twin for many
cars; tests hold the two to the same trajectories, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.actions import STUDY_ACTIONS, Action, check_action
from sim.car import MAX_STEPS, Car, CarParams, apply_action, move
from sim.centreline import wrapped_delta
from sim.course import Course
from sim.env_checks import as_track, check_max_laps, check_seed, check_start_pose, resolve_reward
from sim.laps import crosses_forwards, in_checkpoint
from sim.radar import RadarTable
from sim.spaces import Discrete
from sim.track import Track

if TYPE_CHECKING:
    from sim.render import Renderer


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
    -1000 + distance/10 on a crash. ``reward="progress"`` pays the signed centre-line progress
    of each step (px) with a flat -1000 on a crash; ``"tutorial_copy"``, ``"flat_crash"`` or any
    callable ``f(checkpoints, laps, crashed, distance, progress)`` replaces it.

    ## Starting State
    The track's start pose, at the minimum speed. ``reset(options={"pose": (x, y, angle)})``
    starts elsewhere.

    ## Episode End
    Terminated when the car crashes (``CarParams.crash_test``: by default ``"swept"``, the
    car's body passing over a wall pixel during a step; ``"corners"`` is the study's test of
    the four corners after the step) or, with ``max_laps`` set, when it finishes that many
    laps (``info["finished"]``); truncated after ``max_steps`` steps (2000 by default, the
    study's).

    ## Arguments
    ``track`` (a Track or a bundled map's name), ``actions``, ``params`` (``CarParams``),
    ``max_steps``, ``max_laps``, ``reward``, ``render_mode`` (None, "human" or "rgb_array").

    ``info`` holds distance, speed, angle, x, y (centre), checkpoints (reached so far),
    next_checkpoint (the checkpoint index the car must reach next), laps, steps, crashed,
    finished, progress (signed centre-line progress since reset, px), step_progress (this
    step's), lap_progress (px into the current lap), lap_steps (steps into the current lap),
    lap_time (steps of the last finished lap, or -1) and lap_times (every finished lap's).
    Progress rules: ``sim.laps``.

    Implements: the study, "Simulator", "Car Configuration" and Q-Learning "Reward".
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 60}

    def __init__(
        self,
        track: Track | str,
        *,
        actions: Sequence[Action] = STUDY_ACTIONS,
        params: CarParams | None = None,
        max_steps: int = MAX_STEPS,
        max_laps: int | None = None,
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
        self.course = course = Course.build(self.track, params, radar_table)
        self.params, self.kinematics = course.params, course.kinematics
        self.radar = course.radar
        check_start_pose(course)
        self.max_steps = max_steps
        self.max_laps = check_max_laps(max_laps)
        self.reward_fn = resolve_reward(reward)
        self.render_mode = render_mode
        self.action_space = Discrete(len(self.actions))
        self.observation_space = course.observation_space()
        self.np_random = np.random.default_rng()
        self._size = (self.track.width, self.track.height)
        self._clearance = course.clearance
        self._swept = self.params.crash_test == "swept"
        self._renderer: Renderer | None = None
        self.car: Car | None = None
        self.trail: list[tuple[float, float]] = []

    @property
    def crash_table(self) -> np.ndarray:
        """The course's ``crash_table[k, y, x]`` (see ``Course.crash_table``)."""
        return self.course.crash_table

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
        if angle != int(angle) or int(angle) % self.params.turn_step:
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
        self.finished = False
        self.progress = 0.0
        self.step_progress = 0.0
        self.lap_progress = self.course.start_arc(*self.car.center)
        self.arc = self._arc(self.car.center, 0.0)
        self.lap_start = 0
        self.lap_times: list[int] = []
        self.car.alive = self._clear_at(self._k(), self.car.center) > 0
        self.read_radars(self.car.center)
        self.trail = [self.car.center]
        if self.render_mode == "human":
            self.render()
        return self._obs(), self._info()

    def step(self, action):
        if self.car is None:
            raise RuntimeError("call reset() before step()")
        if not self.car.alive:
            raise RuntimeError("the car has crashed: call reset() before stepping again")
        if self.finished:
            raise RuntimeError("the car has finished its laps: call reset() before stepping again")
        act = self._action(action)
        car = self.car
        before = car.center
        apply_action(car, act, self.params)
        k = self._k()
        start_clear = self._clear_at(k, before)
        travel = car.speed if act.moves else 0  # a turn on the spot covers no distance
        if act.moves:
            move(car, self.kinematics.dirs[k], *self._size)
        self.steps += 1
        after = car.center
        end_clear = self._clear_at(k, after)
        crashed = end_clear == 0 or (self._swept and start_clear <= travel)
        car.alive = not crashed
        self.read_radars(after)
        self.trail.append(after)
        self._advance(before, after, crashed)
        gained = (self._gained_cp, self._gained_lap)
        reward = float(self.reward_fn(*gained, crashed, car.distance, self.step_progress))
        if not math.isfinite(reward):
            raise ValueError(f"the reward function returned {reward} at step {self.steps}")
        terminated = crashed or self.finished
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
    def _car(self) -> Car:
        """The car, after ``reset()`` (before it there is none to read)."""
        if self.car is None:
            raise RuntimeError("call reset() before using the environment")
        return self.car

    @property
    def crashed(self) -> bool:
        return not self._car.alive

    def _k(self) -> int:
        return self.params.heading_index(self._car.angle)

    def _clear_at(self, k: int, center: tuple[float, float]) -> int:
        """The clearance table at heading ``k`` and the pixel holding ``center``."""
        return int(self._clearance[k, math.floor(center[1]), math.floor(center[0])])

    @staticmethod
    def _pixel(center: tuple[float, float]) -> tuple[int, int]:
        """(row, column) of the pixel holding ``center``."""
        return math.floor(center[1]), math.floor(center[0])

    def is_crashed(self, center: tuple[float, float] | None = None) -> bool:
        """Is the car's body (or a corner, for ``crash_test="corners"``) on a wall at ``center``
        (default: where it is)?"""
        return not self._clear_at(self._k(), center or self._car.center) > 0

    def read_radars(self, center: tuple[float, float] | None = None) -> None:
        cx, cy = center or self._car.center
        dirs = self.kinematics.radar_dirs[self._k()]
        self._car.radar = self.radar.read_all(cx, cy, dirs)

    def _arc(self, center: tuple[float, float], fallback: float) -> float:
        value = float(self.course.arc[self._pixel(center)])
        return fallback if math.isnan(value) else value

    def _advance(self, before, after, crashed: bool) -> None:
        """Progress, checkpoints and laps of the step ``before -> after`` (``sim.laps``)."""
        course = self.course
        arc = self._arc(after, self.arc)
        self.step_progress = float(wrapped_delta(self.arc, arc, course.lap_length))
        self.arc = arc
        self.progress += self.step_progress
        self.lap_progress += self.step_progress
        self._gained_cp = self._gained_lap = 0
        if crashed:
            return
        cps = self.track.checkpoints
        if self.next_checkpoint < len(cps):
            cp = cps[self.next_checkpoint]
            forwards = self.lap_progress >= course.checkpoint_arc[self.next_checkpoint]
            if forwards and in_checkpoint(after[0], after[1], cp.x, cp.y, cp.radius):
                self.next_checkpoint += 1
                self.checkpoints += 1
                self._gained_cp = 1
        if self.next_checkpoint == len(cps):
            p, q = course.finish
            if crosses_forwards(before[0], before[1], after[0], after[1], p, q):
                self.laps += 1
                self.next_checkpoint = 0
                self.lap_progress -= course.lap_length
                self.lap_times.append(self.steps - self.lap_start)
                self.lap_start = self.steps
                self._gained_lap = 1
                self.finished = self.max_laps is not None and self.laps >= self.max_laps

    def _action(self, action) -> Action:
        return self.actions[check_action(action, self.actions)]

    def _obs(self) -> np.ndarray:
        return np.array(self._car.radar, dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        cx, cy = self._car.center
        return {
            "distance": float(self._car.distance),
            "speed": int(self._car.speed),
            "angle": int(self._car.angle),
            "x": cx,
            "y": cy,
            "checkpoints": self.checkpoints,
            "next_checkpoint": self.next_checkpoint,
            "laps": self.laps,
            "steps": self.steps,
            "crashed": self.crashed,
            "finished": self.finished,
            "progress": self.progress,
            "step_progress": self.step_progress,
            "lap_progress": self.lap_progress,
            "lap_steps": self.steps - self.lap_start,
            "lap_time": self.lap_times[-1] if self.lap_times else -1,
            "lap_times": list(self.lap_times),
        }

    def hud_text(self) -> str:
        c = self._car
        return (
            f"{self.track.name}  step {self.steps}  speed {c.speed}  dist {c.distance:.0f}  "
            f"cp {self.checkpoints}  laps {self.laps}" + ("  CRASHED" if self.crashed else "")
        )

    @property
    def unwrapped(self) -> RaceEnv:
        return self
