"""The course as plain arrays and numbers: what the compiled kernel reads.

``KernelCourse`` holds, for one track and one car, every table and constant of a ``RaceEnv``
step (``sim.env``): the swept clearance table, the radar ray lengths, the arc-length map, the
headings' unit vectors and radar directions, the action set, the checkpoints with their arc
lengths, the forward-ordered finish line and the start pose. The two per-heading tables are
stored pixel-major (``[y, x, heading]``): a step reads one heading's clearance and five
headings' radars at the same pixel, so pixel-major puts them on one or two cache lines instead
of six.

Everything is copied from the ``sim.course.Course`` that ``RaceEnv`` uses, never recomputed,
so the kernel and ``RaceEnv`` read the same numbers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim import RaceEnv
from sim.car import Car


class KernelCourse(NamedTuple):
    """One track's tables and constants for the kernel (numba takes a NamedTuple as is)."""

    clearance: np.ndarray  # uint8 [y, x, k]: sim.footprint's clearance, pixel-major
    radar: np.ndarray  # uint16 [y, x, direction]: sim.radar's ray lengths, pixel-major
    arc: np.ndarray  # float32 [y, x]: arc length along the centre line (NaN: unmapped)
    dirs: np.ndarray  # float64 [k, 2]: heading k's unit vector (dx, dy)
    radar_dirs: np.ndarray  # int64 [k, radar]: absolute direction of each radar at heading k
    turn: np.ndarray  # int64 [action]: heading change in turn steps (+1 left)
    accel: np.ndarray  # int64 [action]: speed change in speed steps
    moves: np.ndarray  # int64 [action]: 1, or 0 for a turn on the spot (Action.moves)
    checkpoints: np.ndarray  # float64 [i, 3]: x, y, radius, in driving order
    checkpoint_arc: np.ndarray  # float64 [i]: lap progress needed for checkpoint i
    finish: np.ndarray  # float64 [4]: px, py, qx, qy, ordered so forward crossings are +
    width: int
    height: int
    half: float  # half the car's size: centre = position + half
    max_x: float  # the sprite box's largest x (width - size)
    max_y: float
    start_x: float  # the car's position (sprite corner) at reset
    start_y: float
    start_angle: int
    start_lap_progress: float  # Course.start_arc of the start pose
    start_speed: int
    min_speed: int
    max_speed: int
    speed_step: int
    turn_step: int
    swept: bool  # crash_test == "swept": also crash when clearance <= speed
    lap_length: float
    max_laps: int  # 0: no limit


def kernel_course(env: RaceEnv) -> KernelCourse:
    """The tables of ``env``'s course, its action set, car and start pose, for the kernel.

    Raises:
        ValueError: The radar table is not the dense ``lengths[direction, y, x]`` array of
            ``sim.radar.RadarTable`` (the kernel needs it).
    """
    course, params, track = env.course, env.params, env.track
    lengths = getattr(course.radar, "lengths", None)
    shape = (params.n_headings, track.height, track.width)
    if lengths is None or lengths.shape != shape:
        found = None if lengths is None else lengths.shape
        raise ValueError(f"{track.name}: the radar table must be {shape} ray lengths, got {found}")
    car = Car.at(float(track.start.x), float(track.start.y), int(track.start.angle), params)
    (px, py), (qx, qy) = course.finish
    return KernelCourse(
        clearance=np.ascontiguousarray(course.clearance.transpose(1, 2, 0)),
        radar=np.ascontiguousarray(np.asarray(lengths, dtype=np.uint16).transpose(1, 2, 0)),
        arc=np.ascontiguousarray(course.arc, dtype=np.float32),
        dirs=np.array(env.kinematics.dirs, dtype=np.float64),
        radar_dirs=np.array(env.kinematics.radar_dirs, dtype=np.int64),
        turn=np.array([a.turn for a in env.actions], dtype=np.int64),
        accel=np.array([a.accel for a in env.actions], dtype=np.int64),
        moves=np.array([int(a.moves) for a in env.actions], dtype=np.int64),
        checkpoints=np.array(
            [(c.x, c.y, c.radius) for c in track.checkpoints], dtype=np.float64
        ).reshape(-1, 3),
        checkpoint_arc=np.array(course.checkpoint_arc, dtype=np.float64),
        finish=np.array([px, py, qx, qy], dtype=np.float64),
        width=int(track.width),
        height=int(track.height),
        half=0.5 * params.size,
        max_x=float(track.width - params.size),
        max_y=float(track.height - params.size),
        start_x=float(car.position[0]),
        start_y=float(car.position[1]),
        start_angle=int(car.angle),
        start_lap_progress=float(course.start_arc(*car.center)),
        start_speed=int(params.start_speed),
        min_speed=int(params.min_speed),
        max_speed=int(params.max_speed),
        speed_step=int(params.speed_step),
        turn_step=int(params.turn_step),
        swept=params.crash_test == "swept",
        lap_length=float(course.lap_length),
        max_laps=int(env.max_laps or 0),
    )
