"""The car: its parameters, its state, and one step of its motion.

State, exactly the study's list: position, angle, speed, distance, alive, center, radar.
``position`` is the top-left corner of the car's sprite box and ``center`` its middle, as in the
tutorial simulators the study builds on. Headings are integer degrees, counter-clockwise from
east with the image's y axis pointing down, so a car at ``angle`` moves by
``(cos(angle), -sin(angle)) * speed`` (the tutorial's ``cos(radians(360 - angle))`` form).

Implements: the study, "Car Configuration" (state, 15-degree turns, speed >= 10 in steps of 2,
crash on the track's edge).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sim.actions import Action

RADAR_ANGLES = (-90, -45, 0, 45, 90)
"""Radar directions relative to the heading; -90 is the car's right, +90 its left."""

CRASH_TESTS = ("swept", "corners")
"""The crash rules ``CarParams.crash_test`` names (see ``sim.footprint``)."""

CORNER_ANGLES = (30, 150, 210, 330)
"""The four corner points of the car's footprint, relative to its heading (tutorial)."""


MAX_STEPS = 2000
"""The study's episode length: at most this many steps per episode (Table I: 2000 steps), and
the default of every ``max_steps`` in ``sim`` and ``study``."""


@dataclass(frozen=True)
class CarParams:
    """Car constants, each a documented parameter.

    Attributes:
        size: side of the square car sprite in px (40 in the Q-learning copy of the tutorial).
        min_speed: lower speed limit (the study: 10).
        max_speed: upper speed limit; the study names no value, 20 is ours.
        start_speed: speed at reset (the minimum speed, as in the study).
        speed_step: change of speed per speed-up/slow-down (the study: 2).
        turn_step: change of heading per turn in degrees (the study: 15).
        radar_range: radar cap in px (300 in the tutorial simulators).
        radar_angles: radar directions relative to the heading, degrees.
        crash_test: ``"corners"``, the study's rule (a crash when one of the four footprint
            corners ends a step on a wall pixel), or ``"swept"`` (a crash when the car's body
            passes over any wall pixel during the step: no tunnelling through thin walls or
            past pointed tips).
    """

    size: int = 40
    min_speed: int = 10
    max_speed: int = 20
    start_speed: int = 10
    speed_step: int = 2
    turn_step: int = 15
    radar_range: int = 300
    radar_angles: tuple[int, ...] = RADAR_ANGLES
    crash_test: str = "swept"

    def __post_init__(self) -> None:
        if self.crash_test not in CRASH_TESTS:
            raise ValueError(
                f"CarParams.crash_test must be one of {CRASH_TESTS}, got {self.crash_test!r}"
            )
        if not 0 < self.min_speed <= self.start_speed <= self.max_speed:
            raise ValueError(
                "CarParams: need 0 < min_speed <= start_speed <= max_speed, got "
                f"{self.min_speed}, {self.start_speed}, {self.max_speed}"
            )
        if self.turn_step <= 0 or 360 % self.turn_step:
            raise ValueError(f"CarParams.turn_step must divide 360, got {self.turn_step}")
        for a in self.radar_angles:
            if a % self.turn_step:
                raise ValueError(
                    f"CarParams.radar_angles: {a} is not a multiple of turn_step {self.turn_step}"
                )
        if self.radar_range < 1 or self.size < 2 or self.speed_step < 0:
            raise ValueError("CarParams: radar_range >= 1, size >= 2 and speed_step >= 0 needed")

    @property
    def n_headings(self) -> int:
        return 360 // self.turn_step

    def heading_index(self, angle):
        """The index of heading ``angle`` in the per-heading tables (``heading_index``)."""
        return heading_index(angle, self.turn_step)

    @property
    def corner_radius(self) -> float:
        return 0.5 * self.size


def heading_index(angle, turn_step: int):
    """The index ``k`` of heading ``angle`` (degrees, a multiple of ``turn_step``; an int or an
    integer array) in every per-heading table: radar rays, footprint corners, clearance."""
    return (angle % 360) // turn_step


def unit_vector(angle_deg: float) -> tuple[float, float]:
    """Direction of a heading in image coordinates, snapped so that axis directions are exact.

    Snapping matters: ``cos(radians(270))`` is -1.8e-16, not 0, and a ray whose sample points are
    truncated to pixels would then drift one pixel off its column.
    """
    rad = math.radians(angle_deg)
    dx, dy = math.cos(rad), -math.sin(rad)
    return (_snap(dx), _snap(dy))


def _snap(v: float) -> float:
    for exact in (0.0, 0.5, -0.5, 1.0, -1.0):
        if abs(v - exact) < 1e-12:
            return exact
    return v


@dataclass
class Car:
    """One car's state (the study's list)."""

    position: list[float]
    angle: int
    speed: int
    distance: float = 0.0
    alive: bool = True
    radar: list[float] = field(default_factory=lambda: [0.0] * 5)
    size: int = 40

    @property
    def center(self) -> tuple[float, float]:
        half = 0.5 * self.size
        return (self.position[0] + half, self.position[1] + half)

    @classmethod
    def at(cls, x: float, y: float, angle: int, params: CarParams) -> Car:
        """A car whose *centre* is at (x, y)."""
        half = 0.5 * params.size
        return cls(
            position=[x - half, y - half],
            angle=angle % 360,
            speed=params.start_speed,
            radar=[0.0] * len(params.radar_angles),
            size=params.size,
        )


@dataclass(frozen=True)
class Kinematics:
    """Per-heading tables built once from ``CarParams``: the motion direction, the four corner
    offsets and the absolute radar directions of each of the ``360 / turn_step`` headings.

    ``RaceEnv`` and ``BatchRace`` read the same tables, so their arithmetic is the same.
    """

    dirs: tuple[tuple[float, float], ...]
    corner_offsets: tuple[tuple[tuple[float, float], ...], ...]
    radar_dirs: tuple[tuple[int, ...], ...]

    @classmethod
    def of(cls, params: CarParams) -> Kinematics:
        n, step, r = params.n_headings, params.turn_step, params.corner_radius
        dirs = tuple(unit_vector(k * step) for k in range(n))
        offsets = []
        for k in range(n):
            vecs = [unit_vector(k * step + rel) for rel in CORNER_ANGLES]
            offsets.append(tuple((dx * r, dy * r) for dx, dy in vecs))
        radar = tuple(tuple((k + rel // step) % n for rel in params.radar_angles) for k in range(n))
        return cls(dirs, tuple(offsets), radar)


def apply_action(car: Car, action: Action, params: CarParams) -> None:
    """Change heading and speed as the action says (speed clipped to its limits)."""
    car.angle = (car.angle + action.turn * params.turn_step) % 360
    speed = car.speed + action.accel * params.speed_step
    car.speed = min(max(speed, params.min_speed), params.max_speed)


def move(car: Car, direction: tuple[float, float], width: int, height: int) -> None:
    """Advance ``speed`` px along ``direction`` (the heading's unit vector), keep the sprite on
    the map, and add the step to the distance driven.

    The clamp keeps the sprite box inside the image (the tutorial clamps with fixed margins);
    a car pushed against the map's edge then crashes on the border's wall pixels.
    """
    dx, dy = direction
    max_x, max_y = float(width - car.size), float(height - car.size)
    car.position[0] = min(max(car.position[0] + dx * car.speed, 0.0), max_x)
    car.position[1] = min(max(car.position[1] + dy * car.speed, 0.0), max_y)
    car.distance += car.speed


def corners(car: Car, kin: Kinematics, turn_step: int) -> list[tuple[float, float]]:
    """The four footprint corners: ``size / 2`` from the centre at heading + 30/150/210/330."""
    cx, cy = car.center
    return [
        (cx + ox, cy + oy) for ox, oy in kin.corner_offsets[heading_index(car.angle, turn_step)]
    ]
