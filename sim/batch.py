"""``BatchRace``: N cars on one track, stepped together with numpy.

Positions, headings, speeds, radars and crashes are arrays over cars, and a step is a fixed
handful of array operations with no Python loop over cars: this is what lets a NEAT population
of 200 cars drive at millions of car-steps per second. The arithmetic is that of ``RaceEnv``,
operation for operation, so each car follows exactly the trajectory it would follow alone
(tested car for car).

The API follows Gymnasium's vector environments (arrays of shape ``(n_cars,)`` for reward,
terminated and truncated; ``num_envs``, ``single_observation_space``, ``single_action_space``),
except that there is no autoreset: a crashed (or, with ``max_laps``, finished) car stays
where it stopped until ``reset``. ``metadata["autoreset_mode"]`` says so. ``running`` is the
mask of cars still driving.

Implements: the study, "Simulator" and "Car Configuration", for a population at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from sim.actions import STUDY_ACTIONS, Action
from sim.car import CarParams
from sim.centreline import wrapped_delta
from sim.course import Course
from sim.env import as_track, check_max_laps, check_seed, check_start_pose, resolve_reward
from sim.errors import ActionError
from sim.laps import crosses_forwards_batch
from sim.radar import RadarTable
from sim.spaces import Discrete
from sim.track import Track


class BatchRace:
    """N independent cars on one track (see ``RaceEnv`` for the rules of one car).

    Args:
        track: a Track or a bundled map's name.
        n_cars: number of cars.
        actions, params, max_steps, max_laps, reward, radar_table: as for ``RaceEnv``.

    ``step(actions)`` takes an integer array of shape ``(n_cars,)`` and returns
    ``(obs (n_cars, 5) float32, reward (n_cars,), terminated (n_cars,), truncated (n_cars,),
    info)`` where ``info`` is a dict of arrays with ``RaceEnv``'s keys (lap_time is -1 before a
    car's first lap; there is no lap_times list). A car that stopped earlier (crashed or
    finished) gets reward 0 and stays terminated; its action is ignored.
    """

    metadata = {"render_modes": [], "autoreset_mode": "none (stopped cars stay stopped)"}

    def __init__(
        self,
        track: Track | str,
        n_cars: int,
        *,
        actions: Sequence[Action] = STUDY_ACTIONS,
        params: CarParams | None = None,
        max_steps: int = 2000,
        max_laps: int | None = None,
        reward: str | Callable = "study",
        radar_table: RadarTable | None = None,
    ):
        if isinstance(n_cars, bool) or not isinstance(n_cars, int) or n_cars < 1:
            raise ValueError(f"n_cars must be a positive int, got {n_cars!r}")
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive int, got {max_steps!r}")
        self.track = as_track(track)
        self.n_cars = self.num_envs = n_cars
        self.actions = tuple(actions)
        self.course = course = Course.build(self.track, params, radar_table)
        self.params, self.radar = course.params, course.radar
        self.kinematics = course.kinematics
        check_start_pose(course)
        self.max_steps = max_steps
        self.max_laps = check_max_laps(max_laps)
        self.reward_fn = resolve_reward(reward)
        self.single_action_space = Discrete(len(self.actions))
        self.single_observation_space = course.observation_space()
        self.np_random = np.random.default_rng()
        self._build_tables()

    @property
    def crash_table(self) -> np.ndarray:
        """The course's ``crash_table[k, y, x]`` (see ``Course.crash_table``)."""
        return self.course.crash_table

    def _build_tables(self) -> None:
        kin = self.kinematics
        self._turn = np.array([a.turn for a in self.actions], dtype=np.int64)
        self._accel = np.array([a.accel * self.params.speed_step for a in self.actions])
        self._dx = np.array([d[0] for d in kin.dirs])
        self._dy = np.array([d[1] for d in kin.dirs])
        self._radar_dirs = np.array(kin.radar_dirs, dtype=np.int64)
        cps = self.track.checkpoints
        self._cp_x = np.array([c.x for c in cps])
        self._cp_y = np.array([c.y for c in cps])
        self._cp_r2 = np.array([c.radius * c.radius for c in cps])
        self._cp_arc = np.array(self.course.checkpoint_arc)
        self._clear_flat = self.course.clearance.reshape(-1)
        self._arc_flat = self.course.arc.reshape(-1)
        self._swept = self.params.crash_test == "swept"
        self._w, self._h = self.track.width, self.track.height
        self._plane = self._w * self._h

    # -- the vector-env API ------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        """All cars back to the start pose (or ``options["poses"]``: an (n_cars, 3) array of
        centre x, centre y and angle per car)."""
        seed = check_seed(seed)
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
            self.single_action_space.seed(seed)
        n, half = self.n_cars, 0.5 * self.params.size
        poses = (options or {}).get("poses")
        if poses is None:
            s = self.track.start
            poses = np.tile([s.x, s.y, s.angle], (n, 1))
        poses = np.asarray(poses, dtype=float)
        if poses.shape != (n, 3):
            raise ValueError(f"options['poses'] must have shape ({n}, 3), got {poses.shape}")
        if np.any(poses[:, 2] % self.params.turn_step):
            raise ValueError(f"pose angles must be multiples of {self.params.turn_step}")
        on_map = (poses[:, 0] >= 0) & (poses[:, 0] < self._w) & (poses[:, 1] >= 0)
        if not np.all(on_map & (poses[:, 1] < self._h)):
            raise ValueError(f"every pose must lie on the {self._w} x {self._h} map")
        self.px = poses[:, 0] - half
        self.py = poses[:, 1] - half
        self.heading = (poses[:, 2].astype(np.int64) % 360) // self.params.turn_step
        self.speed = np.full(n, self.params.start_speed, dtype=np.int64)
        self.distance = np.zeros(n)
        self.next_checkpoint = np.zeros(n, dtype=np.int64)
        self.checkpoints = np.zeros(n, dtype=np.int64)
        self.laps = np.zeros(n, dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.finished = np.zeros(n, dtype=bool)
        self.progress = np.zeros(n)
        self.step_progress = np.zeros(n)
        self.lap_start = np.zeros(n, dtype=np.int64)
        self.lap_time = np.full(n, -1, dtype=np.int64)
        self.cx, self.cy = self.px + half, self.py + half
        pixel = self._pixel(self.cx, self.cy)
        self.arc = np.nan_to_num(self._arc_flat[pixel].astype(float), nan=0.0)
        self.lap_progress = wrapped_delta(0.0, self.arc, self.course.lap_length)
        self.alive = self._clear_flat[self.heading * self._plane + pixel] > 0
        self.radars = self._read_radars(pixel)
        return self.radars.copy(), self._info()

    @property
    def running(self) -> np.ndarray:
        """Cars still driving: neither crashed nor finished."""
        return self.alive & ~self.finished

    def step(self, actions):
        a = self._check_actions(actions)
        running = self.running
        half = 0.5 * self.params.size
        before_x, before_y = self.cx, self.cy
        p = self.params
        turned = (self.heading + self._turn[a]) % p.n_headings
        self.heading = np.where(running, turned, self.heading)
        speed = np.minimum(np.maximum(self.speed + self._accel[a], p.min_speed), p.max_speed)
        self.speed = np.where(running, speed, self.speed)
        start = self._clear_flat[self.heading * self._plane + self._pixel(before_x, before_y)]
        px = np.minimum(
            np.maximum(self.px + self._dx[self.heading] * self.speed, 0.0), self._w - p.size
        )
        py = np.minimum(
            np.maximum(self.py + self._dy[self.heading] * self.speed, 0.0), self._h - p.size
        )
        self.px = np.where(running, px, self.px)
        self.py = np.where(running, py, self.py)
        self.distance = np.where(running, self.distance + self.speed, self.distance)
        self.steps += running
        self.cx, self.cy = cx, cy = self.px + half, self.py + half
        pixel = self._pixel(cx, cy)
        hit = self._clear_flat[self.heading * self._plane + pixel] == 0
        if self._swept:
            hit |= start <= self.speed
        crashed = running & hit
        self.radars = self._read_radars(pixel)
        driving = running & ~crashed
        self._advance(pixel, running, driving)
        gained_cp, gained_lap = self._laps(before_x, before_y, cx, cy, driving)
        reward = self.reward_fn(gained_cp, gained_lap, crashed, self.distance, self.step_progress)
        reward = np.asarray(reward, float) * running
        if not np.all(np.isfinite(reward)):
            raise ValueError(f"the reward function returned {reward[~np.isfinite(reward)][0]}")
        self.alive = self.alive & ~crashed
        terminated = ~self.running
        truncated = self.running & (self.steps >= self.max_steps)
        return self.radars.copy(), reward, terminated, truncated, self._info()

    # -- the mechanics, for all cars at once ------------------------------------------------
    def _pixel(self, cx: np.ndarray, cy: np.ndarray) -> np.ndarray:
        """Flat index ``y * width + x`` of the pixel holding each car's centre."""
        return np.floor(cy).astype(np.int64) * self._w + np.floor(cx).astype(np.int64)

    def _read_radars(self, pixel: np.ndarray) -> np.ndarray:
        idx = self._radar_dirs[self.heading] * self._plane + pixel[:, None]
        return self.radar.flat[idx].astype(np.float32)

    def _advance(self, pixel: np.ndarray, running: np.ndarray, driving: np.ndarray) -> None:
        """Signed centre-line progress of this step (``sim.centreline``), for running cars."""
        arc = self._arc_flat[pixel].astype(float)
        arc = np.where(np.isnan(arc), self.arc, arc)
        delta = wrapped_delta(self.arc, arc, self.course.lap_length)
        self.step_progress = np.where(running, delta, 0.0)
        self.arc = np.where(running, arc, self.arc)
        self.progress = self.progress + self.step_progress
        self.lap_progress = self.lap_progress + self.step_progress

    def _laps(self, bx, by, cx, cy, driving):
        """Checkpoint and finish-line gains of this step (see ``sim.laps``)."""
        n_cp = len(self._cp_x)
        k = np.minimum(self.next_checkpoint, n_cp - 1)
        dx, dy = cx - self._cp_x[k], cy - self._cp_y[k]
        inside = driving & (self.next_checkpoint < n_cp) & (dx * dx + dy * dy <= self._cp_r2[k])
        inside &= self.lap_progress >= self._cp_arc[k]
        self.next_checkpoint += inside
        self.checkpoints += inside
        at_finish = driving & (self.next_checkpoint == n_cp)
        if not at_finish.any():  # the common case: nobody is on the last stretch
            return inside.astype(np.int64), np.zeros(self.n_cars, dtype=np.int64)
        p, q = self.course.finish
        lap = at_finish & crosses_forwards_batch(bx, by, cx, cy, p, q)
        self.laps += lap
        self.next_checkpoint = np.where(lap, 0, self.next_checkpoint)
        self.lap_progress = np.where(lap, self.lap_progress - self.course.lap_length,
                                     self.lap_progress)  # fmt: skip
        self.lap_time = np.where(lap, self.steps - self.lap_start, self.lap_time)
        self.lap_start = np.where(lap, self.steps, self.lap_start)
        if self.max_laps is not None:
            self.finished |= self.laps >= self.max_laps
        return inside.astype(np.int64), lap.astype(np.int64)

    def _check_actions(self, actions) -> np.ndarray:
        a = np.asarray(actions)
        if a.shape != (self.n_cars,) or a.dtype.kind not in "iu":
            raise ActionError(
                f"actions must be an integer array of shape ({self.n_cars},), "
                f"got shape {a.shape} dtype {a.dtype}"
            )
        if a.size and (a.min() < 0 or a.max() >= len(self.actions)):
            bad = a[(a < 0) | (a >= len(self.actions))][0]
            raise ActionError(f"action {bad} is outside the action set 0..{len(self.actions) - 1}")
        return a

    def _info(self) -> dict[str, np.ndarray]:
        return {
            "distance": self.distance.copy(),
            "speed": self.speed.copy(),
            "angle": self.heading * self.params.turn_step,
            "x": self.cx.copy(),
            "y": self.cy.copy(),
            "checkpoints": self.checkpoints.copy(),
            "next_checkpoint": self.next_checkpoint.copy(),
            "laps": self.laps.copy(),
            "steps": self.steps.copy(),
            "crashed": ~self.alive,
            "finished": self.finished.copy(),
            "progress": self.progress.copy(),
            "step_progress": self.step_progress.copy(),
            "lap_progress": self.lap_progress.copy(),
            "lap_steps": self.steps - self.lap_start,
            "lap_time": self.lap_time.copy(),
        }
