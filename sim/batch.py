"""``BatchRace``: N cars on one track, stepped together with numpy.

Positions, headings, speeds, radars and crashes are arrays over cars, and a step is a fixed
handful of array operations with no Python loop over cars: this is what lets a NEAT population
of 200 cars drive at millions of car-steps per second. The arithmetic is that of ``RaceEnv``,
operation for operation, so each car follows exactly the trajectory it would follow alone
(tested car for car).

A step touches only the running cars (``running_index``, kept up to date as cars stop), and its
fixed cost is kept small, because for a population of a few hundred cars the number of numpy
calls, not the number of cars, sets the time of a step: the per-heading and per-speed
arithmetic is looked up in tables built once (the tables hold the very numbers ``RaceEnv``
computes), and the checkpoint and finish-line tests run only on the cars they can concern.

The API follows Gymnasium's vector environments (arrays of shape ``(n_cars,)`` for reward,
terminated and truncated; ``num_envs``, ``single_observation_space``, ``single_action_space``),
except that there is no autoreset: a crashed (or, with ``max_laps``, finished) car stays
where it stopped until ``reset``. ``metadata["autoreset_mode"]`` says so. ``running`` is the
mask of cars still driving. ``step_running`` is a faster step for drivers that keep their
own books (no observation, reward or info built).

``info`` is a ``sim.batch_info.BatchInfo``: a mapping with the keys of a dict of arrays whose
arrays are computed when read, from a snapshot of the state taken at the step, so a driver
that reads none of them pays for none. The car state lives in three blocks (floats, integers,
flags; one row per quantity, ``sim.batch_kernel.REAL``, ``WHOLE``, ``FLAG``), the attributes
``px``, ``distance``, ``laps``, ``alive``, ... are their rows, and the snapshot is three copies.

Implements: the study, "Simulator" and "Car Configuration", for a population at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from sim import batch_kernel
from sim.actions import STUDY_ACTIONS, Action
from sim.batch_info import BatchInfo, InfoTables
from sim.car import MAX_STEPS, CarParams
from sim.centreline import wrapped_delta
from sim.course import Course
from sim.env_checks import as_track, check_max_laps, check_seed, check_start_pose, resolve_reward
from sim.errors import ActionError
from sim.laps import crosses_forwards
from sim.radar import RadarTable
from sim.rewards import CHECKPOINT_REWARD, CRASH_PENALTY, FINISH_REWARD, REWARDS
from sim.spaces import Discrete
from sim.track import Track


def near_box_mask(box: tuple[float, float, float, float], width: int, height: int) -> np.ndarray:
    """Flat mask of the pixels ``(x, y)`` with a point inside ``box`` = (x0, x1, y0, y1): the
    cars whose centre is on one of them may cross the finish line this step."""
    near = np.zeros((height, width), dtype=bool)
    x0, x1 = max(0, int(np.floor(box[0]))), max(0, int(np.floor(box[1])) + 1)
    y0, y1 = max(0, int(np.floor(box[2]))), max(0, int(np.floor(box[3])) + 1)
    near[y0:y1, x0:x1] = True
    return near.reshape(-1)


class BatchRace:
    """N independent cars on one track (see ``RaceEnv`` for the rules of one car).

    Args:
        track: a Track or a bundled map's name.
        n_cars: number of cars.
        actions: as for ``RaceEnv``.
        params: as for ``RaceEnv``.
        max_steps: as for ``RaceEnv``.
        max_laps: as for ``RaceEnv``.
        reward: as for ``RaceEnv``.
        radar_table: as for ``RaceEnv``.
        compiled: step with the numba-compiled loop (``sim.batch_kernel``) rather than numpy;
            the same motion, bit for bit. Default: when numba is installed.

    ``step(actions)`` takes an integer array of shape ``(n_cars,)`` and returns
    ``(obs (n_cars, 5) float32, reward (n_cars,), terminated (n_cars,), truncated (n_cars,),
    info)`` where ``info`` maps ``RaceEnv``'s keys to arrays over cars (a ``BatchInfo``, read
    like a dict; lap_time is -1 before a car's first lap; there is no lap_times list). A car
    that stopped earlier (crashed or finished) gets reward 0 and stays terminated; its action
    is ignored.
    """

    metadata = {"render_modes": [], "autoreset_mode": "none (stopped cars stay stopped)"}

    def __init__(
        self,
        track: Track | str,
        n_cars: int,
        *,
        actions: Sequence[Action] = STUDY_ACTIONS,
        params: CarParams | None = None,
        max_steps: int = MAX_STEPS,
        max_laps: int | None = None,
        reward: str | Callable = "study",
        radar_table: RadarTable | None = None,
        compiled: bool | None = None,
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
        if compiled and not batch_kernel.AVAILABLE:
            raise ImportError("compiled=True needs numba: pip install 'neat-vs-qlearning[fast]'")
        self.compiled = batch_kernel.AVAILABLE if compiled is None else bool(compiled)
        self._reward_id = _kernel_reward_id(self.reward_fn)
        self._build_tables()

    @property
    def crash_table(self) -> np.ndarray:
        """The course's ``crash_table[k, y, x]`` (see ``Course.crash_table``)."""
        return self.course.crash_table

    def _build_tables(self) -> None:
        """Everything a step looks up, precomputed once with ``RaceEnv``'s arithmetic.

        A car's heading ``k`` and speed ``v`` are one *motion* index ``k * n_speeds + v``;
        per motion the tables hold the next motion for each action (the turn, then the speed
        change clipped to the limits), the move ``dx(k) * v`` and ``dy(k) * v``, the offset of
        heading ``k``'s clearance plane and of the radar directions' planes.
        """
        kin, p = self.kinematics, self.params
        self._w, self._h = self.track.width, self.track.height
        self._plane = self._w * self._h
        self._n_speeds = n_speeds = p.max_speed + 1
        heading = np.repeat(np.arange(p.n_headings, dtype=np.int64), n_speeds)
        speed = np.tile(np.arange(n_speeds, dtype=np.int64), p.n_headings)
        self._heading_of, self._speed_of = heading, speed
        turn = np.array([a.turn for a in self.actions], dtype=np.int64)
        accel = np.array([a.accel * p.speed_step for a in self.actions], dtype=np.int64)
        turned = (heading[:, None] + turn) % p.n_headings
        sped = np.minimum(np.maximum(speed[:, None] + accel, p.min_speed), p.max_speed)
        self._next_motion = turned * n_speeds + sped  # [motion, action]
        self._moves = np.array([int(a.moves) for a in self.actions], dtype=np.int64)
        self._all_move = bool(self._moves.all())
        dx = np.array([d[0] for d in kin.dirs])
        dy = np.array([d[1] for d in kin.dirs])
        self._move_x, self._move_y = dx[heading] * speed, dy[heading] * speed
        self._clear_plane = heading * self._plane
        self._radar_planes = np.array(kin.radar_dirs, dtype=np.int64)[heading] * self._plane
        self._max_x, self._max_y = self._w - p.size, self._h - p.size
        self._half = 0.5 * p.size
        cps = self.track.checkpoints
        self._n_cp = len(cps)
        # an arc past the last checkpoint's that no car reaches: index it with next_checkpoint
        # directly, even for cars on the last stretch (next_checkpoint == n_cp)
        self._cp_x = np.array([c.x for c in cps] + [0])
        self._cp_y = np.array([c.y for c in cps] + [0])
        self._cp_r2 = np.array([c.radius * c.radius for c in cps] + [-1])
        self._cp_arc = np.array(list(self.course.checkpoint_arc) + [np.inf])
        self._clear_flat = self.course.clearance.reshape(-1)
        self._arc_flat = self.course.arc.reshape(-1).astype(float)  # float64 once, not per step
        self._swept = p.crash_test == "swept"
        (px, py), (qx, qy) = self.course.finish
        reach = p.max_speed  # a car's centre moves at most this far in a step
        box = (min(px, qx) - reach, max(px, qx) + reach, min(py, qy) - reach, max(py, qy) + reach)
        self._finish_box = box
        self._kernel_tables = self._packed_tables()
        self._info_tables = InfoTables(self._half, p.turn_step, self._heading_of, self._speed_of)
        self._near_finish = near_box_mask(box, self._w, self._h)

    def _packed_tables(self) -> tuple[np.ndarray, ...]:
        """The step's tables packed as ``sim.batch_kernel.advance`` takes them, in its order
        and with its column and entry names (``SPEED``, ``CLEAR_PLANE``, ``RADAR_PLANES``;
        ``CP_X``, ...; ``HALF``, ...; ``WIDTH``, ...)."""
        motions = np.column_stack([self._speed_of, self._clear_plane, self._radar_planes])
        moves = np.column_stack([self._move_x, self._move_y]).astype(float)
        checkpoints = np.column_stack([self._cp_x, self._cp_y, self._cp_r2, self._cp_arc])
        (px, py), (qx, qy) = self.course.finish
        rewards = (CHECKPOINT_REWARD, FINISH_REWARD, CRASH_PENALTY)
        car = (self._half, self._max_x, self._max_y, self.course.lap_length)
        geometry = np.array([*car, px, py, qx, qy, *self._finish_box, *rewards])
        limits = (self.max_laps or 0, self.max_steps, self._reward_id)
        settings = np.array([self._w, int(self._swept), self._n_cp, *limits], dtype=np.int64)
        return (
            self._next_motion,
            self._moves,
            motions,
            moves,
            self._clear_flat,
            self.radar.flat,
            self._arc_flat,
            checkpoints.astype(float),
            geometry,
            settings,
        )

    # -- the vector-env API ------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        """All cars back to the start pose (or ``options["poses"]``: an (n_cars, 3) array of
        centre x, centre y and angle per car)."""
        seed = check_seed(seed)
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
            self.single_action_space.seed(seed)
        n, half = self.n_cars, self._half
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
        # the state attributes are the rows of three blocks (see sim.batch_kernel.REAL, ...)
        self._real = np.zeros((len(batch_kernel.REAL), n))
        self._whole = np.zeros((len(batch_kernel.WHOLE), n), dtype=np.int64)
        self._flag = np.zeros((len(batch_kernel.FLAG), n), dtype=bool)
        (
            self.px,
            self.py,
            self.distance,
            self.arc,
            self.progress,
            self.lap_progress,
            self.step_progress,
        ) = self._real
        (
            self.motion,
            self.pixel,
            self.next_checkpoint,
            self.checkpoints,
            self.laps,
            self.steps,
            self.lap_start,
            self.lap_time,
        ) = self._whole
        self.alive, self.finished = self._flag
        self.px[:] = poses[:, 0] - half
        self.py[:] = poses[:, 1] - half
        heading = self.params.heading_index(poses[:, 2].astype(np.int64))
        self.motion[:] = heading * self._n_speeds + self.params.start_speed
        self.lap_time[:] = -1
        cx, cy = self.cx, self.cy
        self.pixel[:] = np.floor(cy).astype(np.int64) * self._w + np.floor(cx).astype(np.int64)
        self.arc[:] = np.nan_to_num(self._arc_flat[self.pixel], nan=0.0)
        self.lap_progress[:] = wrapped_delta(0.0, self.arc, self.course.lap_length)
        self.alive[:] = self._clear_flat[self._clear_plane[self.motion] + self.pixel] > 0
        radar = self.radar.flat[self._radar_planes[self.motion] + self.pixel[:, None]]
        self.radars = radar.astype(np.float32)
        self._kernel_state = (self._real, self._whole, self._flag, self.radars)
        self.laps_gained = 0
        self._t = 0
        self._running = np.flatnonzero(self.alive)
        self._events = np.empty((3, n), dtype=bool)
        self._still = np.empty(n, dtype=np.int64)
        self._scratch = (np.empty(n), np.empty((2, n), dtype=bool))  # for step_running
        return self.radars.copy(), self.info()

    @property
    def heading(self) -> np.ndarray:
        """Each car's heading index ``k`` (its angle is ``k * turn_step`` degrees)."""
        return self._heading_of[self.motion]

    @property
    def speed(self) -> np.ndarray:
        """Each car's speed, px per step."""
        return self._speed_of[self.motion]

    @property
    def cx(self) -> np.ndarray:
        """Each car's centre, x."""
        return self.px + self._half

    @property
    def cy(self) -> np.ndarray:
        """Each car's centre, y."""
        return self.py + self._half

    @property
    def running(self) -> np.ndarray:
        """Cars still driving: neither crashed nor finished."""
        return self.alive & ~self.finished

    @property
    def running_index(self) -> np.ndarray:
        """The indices of the cars still driving, ascending. A new array whenever a car stops
        (the same object otherwise), so ``is`` tells whether any car stopped."""
        return self._running

    def step(self, actions):
        self._check_reset()
        a = self._check_actions(actions, self.n_cars)
        moved = self._running
        n = self.n_cars
        reward = np.zeros(n)
        ends = np.empty((2, n), dtype=bool)  # terminated, truncated
        if self.compiled:
            crashed, got_cp, got_lap = self._advance_compiled(a[moved], reward, ends)
        else:
            crashed, got_cp, got_lap = self._advance(a[moved])
            running = self.running
            np.logical_not(running, out=ends[0])
            np.logical_and(running, self.steps >= self.max_steps, out=ends[1])
        if moved.size and not (self.compiled and self._reward_id >= 0):
            gained_cp = np.zeros(moved.size, dtype=np.int64)
            gained_cp[got_cp] = 1
            gained_lap = np.zeros(moved.size, dtype=np.int64)
            gained_lap[got_lap] = 1
            distance, progress = self.distance[moved], self.step_progress[moved]
            r = self.reward_fn(gained_cp, gained_lap, crashed, distance, progress)
            r = np.asarray(r, dtype=float)
            if not np.isfinite(r).all():
                raise ValueError(f"the reward function returned {r[~np.isfinite(r)][0]}")
            reward[moved] = r
        terminated, truncated = ends
        return self.radars.copy(), reward, terminated, truncated, self.info()

    def step_running(self, actions) -> None:
        """Step only the running cars, ``actions[i]`` for car ``running_index[i]``: the fast
        path for a driver that keeps its own books (a NEAT generation). Builds no
        observation, reward or info: read the state arrays (``radars``, ``distance``,
        ``speed``, ``laps``, ``finished``, ...) and ``laps_gained`` (laps completed in this
        step, by all cars) instead. The same motion as ``step``."""
        self._check_reset()
        a = self._check_actions(actions, len(self._running))
        if self.compiled:
            self._advance_compiled(a, *self._scratch)
        else:
            self._advance(a)

    def kernel_arguments(self) -> tuple[np.ndarray, ...]:
        """The arrays ``sim.batch_kernel.advance`` takes after ``(running, actions, t)``: the
        state blocks and radars, the tables, and the scratch outputs, in its order.

        For a compiled driver that steps the running cars in its own loop (the NEAT
        generation's, ``study.neat_drive_kernel``); it must then hand back the clock and the
        running cars with ``kernel_stepped``. Needs ``compiled`` (the tables are the compiled
        step's) and a ``reset()``.
        """
        self._check_reset()
        if not self.compiled:
            raise RuntimeError("kernel_arguments() needs a compiled BatchRace (numba)")
        outputs = (self._events, self._still, *self._scratch)
        return (*self._kernel_state, *self._kernel_tables, *outputs)

    def kernel_stepped(self, t: int, running: np.ndarray, laps_gained: int) -> None:
        """After a compiled driver's steps: the step count ``t`` is the environment's, the cars
        ``running`` (ascending indices) are still driving, and ``laps_gained`` laps were
        finished in the last step. ``running_index`` is a new array only when a car stopped."""
        self._t = int(t)
        if running.size != self._running.size:
            self._running = running.copy()
        self.laps_gained = int(laps_gained)

    # -- the mechanics, for the running cars at once ----------------------------------------
    def _check_reset(self) -> None:
        if not hasattr(self, "_running"):
            raise RuntimeError("call reset() before step()")

    def _advance(self, a: np.ndarray):
        """Move the running cars (``a``: their actions, in ``running_index`` order), then
        update crashes, radars, progress, checkpoints and laps. Returns, for those cars,
        whether each crashed, and the positions among them of the cars that reached a
        checkpoint and of those that finished a lap (lists)."""
        i = self._running
        self.laps_gained = 0
        self.step_progress[:] = 0.0
        if i.size == 0:
            return np.zeros(0, bool), [], []
        motion = self._next_motion[self.motion[i], a]
        plane = self._clear_plane[motion]
        start = self._clear_flat[plane + self.pixel[i]]
        before_x, before_y = self.px[i], self.py[i]
        move_x, move_y = self._move_x[motion], self._move_y[motion]
        speed = self._speed_of[motion]
        if not self._all_move:  # turns on the spot (Action.moves False) cover no distance
            moves = self._moves[a]
            move_x, move_y, speed = move_x * moves, move_y * moves, speed * moves
        px, py = before_x + move_x, before_y + move_y
        np.minimum(np.maximum(px, 0.0, out=px), self._max_x, out=px)
        np.minimum(np.maximum(py, 0.0, out=py), self._max_y, out=py)
        cx, cy = px + self._half, py + self._half
        pixel = cy.astype(np.int64) * self._w + cx.astype(np.int64)  # centres are >= 0: floor
        crashed = self._clear_flat[plane + pixel] == 0
        if self._swept:
            crashed |= start <= speed
        self._t += 1
        self.motion[i], self.px[i], self.py[i], self.pixel[i] = motion, px, py, pixel
        self.steps[i] = self._t
        self.distance[i] += speed
        self.radars[i] = self.radar.flat[self._radar_planes[motion] + pixel[:, None]]
        lap_progress = self._progress(i, pixel)
        before = (before_x + self._half, before_y + self._half)
        got, lap = self._laps(i, pixel, before, (cx, cy), lap_progress, crashed)
        self.lap_progress[i] = lap_progress
        if np.count_nonzero(crashed) or (self.laps_gained and self.max_laps is not None):
            self.alive[i[crashed]] = False
            self._running = i[~(crashed | self.finished[i])]
        return crashed, got, lap

    def _advance_compiled(self, a: np.ndarray, reward: np.ndarray, ends: np.ndarray):
        """``_advance`` by ``sim.batch_kernel.advance``, one compiled loop over the cars, which
        also fills ``reward`` (for a reward of ``sim.rewards.REWARDS``) and ``ends``
        (terminated and truncated, per car). Returns, for the cars that moved, whether each
        crashed, reached a checkpoint and finished a lap (boolean masks)."""
        i = self._running
        self._t += 1
        state, tables = self._kernel_state, self._kernel_tables
        out = (self._events, self._still, reward, ends)  # whole arrays: one compiled signature
        self.laps_gained, n_still = batch_kernel.advance(i, a, self._t, *state, *tables, *out)
        if n_still != i.size:
            self._running = self._still[:n_still].copy()
        crashed, got_cp, got_lap = self._events[:, : i.size]
        return crashed, got_cp, got_lap

    def _progress(self, i: np.ndarray, pixel: np.ndarray) -> np.ndarray:
        """Signed centre-line progress of this step (``sim.centreline``) for cars ``i``;
        returns their new ``lap_progress`` (stored by the caller after the lap rules)."""
        before = self.arc[i]
        arc = self._arc_flat[pixel]
        np.copyto(arc, before, where=np.isnan(arc))  # off the map of arcs: no progress
        delta = wrapped_delta(before, arc, self.course.lap_length)
        self.arc[i] = arc
        self.step_progress[i] = delta
        self.progress[i] += delta
        return self.lap_progress[i] + delta

    def _laps(self, i, pixel, before, after, lap_progress, crashed):
        """Checkpoint and finish-line gains of this step for the running cars ``i``, given
        their pixels, their centres ``before`` and ``after`` the move (x and y arrays), their new
        ``lap_progress`` (updated); returns the positions among them of the cars that reached
        their next checkpoint and of those that finished a lap. See ``sim.laps``.

        The rules are ``RaceEnv``'s, applied only to the cars they can concern: a checkpoint's
        circle is tested for the cars that have come far enough along the lap for it, and the
        finish line for the cars on the last stretch whose centre is within a step of it (a
        per-pixel mask picks them; the exact test then runs car by car with ``RaceEnv``'s own
        function on the same floats). A car that crashed in this step gains nothing.
        """
        k = self.next_checkpoint[i]
        got = (lap_progress >= self._cp_arc[k]).nonzero()[0]
        if got.size:
            kg = k[got]
            dx, dy = after[0][got] - self._cp_x[kg], after[1][got] - self._cp_y[kg]
            got = got[(dx * dx + dy * dy <= self._cp_r2[kg]) & ~crashed[got]]
            k[got] += 1
            cars = i[got]
            self.next_checkpoint[cars] = k[got]
            self.checkpoints[cars] += 1
        lap = []
        near = ((k == self._n_cp) & self._near_finish[pixel]).nonzero()[0]
        if near.size:
            x0, x1, y0, y1 = self._finish_box
            p, q = self.course.finish
            coords = (c[near].tolist() for c in (*before, *after))
            for j, bx, by, x, y, hit in zip(near.tolist(), *coords, crashed[near].tolist()):
                if not hit and x0 <= x <= x1 and y0 <= y <= y1:
                    if crosses_forwards(bx, by, x, y, p, q):
                        lap.append(j)
            if lap:
                lap_progress[lap] -= self.course.lap_length
                self._finish_laps(i[lap])
        return got, lap

    def _finish_laps(self, cars: np.ndarray) -> None:
        """Cars ``cars`` crossed the finish line after their last checkpoint."""
        self.next_checkpoint[cars] = 0
        self.laps[cars] += 1
        self.laps_gained = len(cars)
        self.lap_time[cars] = self.steps[cars] - self.lap_start[cars]
        self.lap_start[cars] = self.steps[cars]
        if self.max_laps is not None:
            self.finished[cars] = self.laps[cars] >= self.max_laps

    def _check_actions(self, actions, n: int) -> np.ndarray:
        a = np.asarray(actions)
        if a.shape != (n,) or a.dtype.kind not in "iu":
            raise ActionError(
                f"actions must be an integer array of shape ({n},), "
                f"got shape {a.shape} dtype {a.dtype}"
            )
        # one comparison catches both ends: a negative int becomes a huge unsigned one
        unsigned = a.view(np.uint64) if a.dtype.itemsize == 8 else a.astype(np.uint64)
        if np.count_nonzero(unsigned >= len(self.actions)):
            bad = a[(a < 0) | (a >= len(self.actions))][0]
            raise ActionError(f"action {bad} is outside the action set 0..{len(self.actions) - 1}")
        if a.dtype != np.int64 or not a.flags.c_contiguous:  # what the compiled step takes
            a = np.ascontiguousarray(a, dtype=np.int64)
        return a

    def info(self) -> BatchInfo:
        """The info of the current state: a snapshot, its arrays computed when read."""
        snapshot = (self._real.copy(), self._whole.copy(), self._flag.copy())
        return BatchInfo(*snapshot, self._info_tables)


def _kernel_reward_id(reward_fn: Callable) -> int:
    """``sim.batch_kernel.REWARD_IDS``' id of ``reward_fn`` when it is one of
    ``sim.rewards.REWARDS`` (the compiled step computes it), else -1 (the step calls it)."""
    for name, fn in REWARDS.items():
        if reward_fn is fn:
            return batch_kernel.REWARD_IDS[name]
    return -1
