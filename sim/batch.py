"""``BatchRace``: N cars on one track, stepped together with numpy.

Positions, headings, speeds, radars and crashes are arrays over cars, and a step is a fixed
handful of array operations with no Python loop over cars: this is what lets a NEAT population
of 200 cars drive at millions of car-steps per second. The arithmetic is that of ``RaceEnv``,
operation for operation, so each car follows exactly the trajectory it would follow alone
(tested car for car).

The API follows Gymnasium's vector environments (arrays of shape ``(n_cars,)`` for reward,
terminated and truncated; ``num_envs``, ``single_observation_space``, ``single_action_space``),
except that there is no autoreset: a crashed car stays crashed, frozen where it hit the wall,
until ``reset``. ``metadata["autoreset_mode"]`` says so.

Implements: the study, "Simulator" and "Car Configuration", for a population at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from sim.actions import STUDY_ACTIONS, Action
from sim.car import CarParams
from sim.course import Course
from sim.env import as_track, check_seed, check_start_pose, resolve_reward
from sim.errors import ActionError
from sim.progress import crosses_segment_batch
from sim.radar import RadarTable
from sim.spaces import Discrete
from sim.track import Track


class BatchRace:
    """N independent cars on one track (see ``RaceEnv`` for the rules of one car).

    Args:
        track: a Track or a bundled map's name.
        n_cars: number of cars.
        actions, params, max_steps, reward, radar_table: as for ``RaceEnv``.

    ``step(actions)`` takes an integer array of shape ``(n_cars,)`` and returns
    ``(obs (n_cars, 5) float32, reward (n_cars,), terminated (n_cars,), truncated (n_cars,),
    info)`` where ``info`` is a dict of arrays: distance, speed, angle, x, y, checkpoints,
    next_checkpoint, laps, steps, crashed. A car that crashed earlier gets reward 0 and stays
    terminated; its action is ignored.
    """

    metadata = {"render_modes": [], "autoreset_mode": "none (crashed cars stay crashed)"}

    def __init__(
        self,
        track: Track | str,
        n_cars: int,
        *,
        actions: Sequence[Action] = STUDY_ACTIONS,
        params: CarParams | None = None,
        max_steps: int = 2000,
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
        course = Course.build(self.track, params, radar_table)
        self.params, self.crash_table, self.radar = course.params, course.crash_table, course.radar
        self.kinematics = course.kinematics
        check_start_pose(self.track, self.params, self.crash_table)
        self.max_steps = max_steps
        self.reward_fn = resolve_reward(reward)
        self.single_action_space = Discrete(len(self.actions))
        self.single_observation_space = course.observation_space()
        self.np_random = np.random.default_rng()
        self._build_tables()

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
        self._crash_flat = self.crash_table.reshape(-1)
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
        self.cx, self.cy = self.px + half, self.py + half
        pixel = self._pixel(self.cx, self.cy)
        self.alive = ~self._crash_flat[self.heading * self._plane + pixel]
        self.radars = self._read_radars(pixel)
        return self.radars.copy(), self._info()

    def step(self, actions):
        a = self._check_actions(actions)
        alive = self.alive
        half = 0.5 * self.params.size
        before_x, before_y = self.cx, self.cy
        p = self.params
        self.heading = np.where(alive, (self.heading + self._turn[a]) % p.n_headings, self.heading)
        speed = np.minimum(np.maximum(self.speed + self._accel[a], p.min_speed), p.max_speed)
        self.speed = np.where(alive, speed, self.speed)
        px = np.minimum(
            np.maximum(self.px + self._dx[self.heading] * self.speed, 0.0), self._w - p.size
        )
        py = np.minimum(
            np.maximum(self.py + self._dy[self.heading] * self.speed, 0.0), self._h - p.size
        )
        self.px = np.where(alive, px, self.px)
        self.py = np.where(alive, py, self.py)
        self.distance = np.where(alive, self.distance + self.speed, self.distance)
        self.steps += alive
        self.cx, self.cy = cx, cy = self.px + half, self.py + half
        pixel = self._pixel(cx, cy)
        crashed = alive & self._crash_flat[self.heading * self._plane + pixel]
        self.radars = self._read_radars(pixel)
        driving = alive & ~crashed
        gained_cp, gained_lap = self._progress(before_x, before_y, cx, cy, driving)
        reward = self.reward_fn(gained_cp, gained_lap, crashed, self.distance) * alive
        self.alive = driving
        terminated = ~driving
        truncated = driving & (self.steps >= self.max_steps)
        return self.radars.copy(), np.asarray(reward, float), terminated, truncated, self._info()

    # -- the mechanics, for all cars at once ------------------------------------------------
    def _pixel(self, cx: np.ndarray, cy: np.ndarray) -> np.ndarray:
        """Flat index ``y * width + x`` of the pixel holding each car's centre."""
        return np.floor(cy).astype(np.int64) * self._w + np.floor(cx).astype(np.int64)

    def _read_radars(self, pixel: np.ndarray) -> np.ndarray:
        idx = self._radar_dirs[self.heading] * self._plane + pixel[:, None]
        return self.radar.flat[idx].astype(np.float32)

    def _progress(self, bx, by, cx, cy, driving):
        """Checkpoint and finish-line gains of this step (see ``sim.progress``)."""
        n_cp = len(self._cp_x)
        k = np.minimum(self.next_checkpoint, n_cp - 1)
        dx, dy = cx - self._cp_x[k], cy - self._cp_y[k]
        inside = driving & (self.next_checkpoint < n_cp) & (dx * dx + dy * dy <= self._cp_r2[k])
        self.next_checkpoint += inside
        self.checkpoints += inside
        at_finish = driving & (self.next_checkpoint == n_cp)
        if not at_finish.any():  # the common case: nobody is on the last stretch
            return inside.astype(np.int64), np.zeros(self.n_cars, dtype=np.int64)
        p, q = self.track.finish_line
        lap = at_finish & crosses_segment_batch(bx, by, cx, cy, p, q)
        self.laps += lap
        self.next_checkpoint = np.where(lap, 0, self.next_checkpoint)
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
        }
