"""The straightforward simulator the fast one is measured against.

One car at a time, in plain Python, reading pixels with ``Surface.get_at`` the way the pygame
"AI car" tutorial simulators do: four corner reads for the crash test and five radars that step
one pixel at a time. Same rules as ``sim.RaceEnv`` (same kinematics tables, same ray), so both
simulators compute the same thing; only the method differs.
"""

from __future__ import annotations

import math

import pygame

from sim.actions import STUDY_ACTIONS
from sim.car import Car, CarParams, Kinematics, apply_action, corners, move


class TutorialStyleCars:
    """N cars, each stepped by a Python loop with per-pixel ``get_at`` reads."""

    def __init__(self, track, n_cars: int, params: CarParams | None = None):
        self.track = track
        self.params = params or CarParams()
        self.kin = Kinematics.of(self.params)
        self.surface = pygame.image.load(str(track.image_path))
        self.wall = tuple(track.wall_color)
        self.n_cars = n_cars

    def reset(self):
        s = self.track.start
        self.cars = [Car.at(s.x, s.y, s.angle, self.params) for _ in range(self.n_cars)]
        return [self._radars(c) for c in self.cars]

    def _is_wall(self, x: float, y: float) -> bool:
        ix, iy = math.floor(x), math.floor(y)
        w, h = self.surface.get_size()
        if ix < 0 or iy < 0 or ix >= w or iy >= h:
            return True
        return tuple(self.surface.get_at((ix, iy)))[:3] == self.wall

    def _radars(self, car: Car) -> list[float]:
        cx, cy = car.center
        x0, y0 = math.floor(cx), math.floor(cy)
        out = []
        for rel in self.params.radar_angles:
            dx, dy = self.kin.dirs[((car.angle + rel) % 360) // self.params.turn_step]
            length = 0
            while length < self.params.radar_range and not self._is_wall(
                x0 + math.floor(length * dx), y0 + math.floor(length * dy)
            ):
                length += 1
            out.append(float(length))
        return out

    def step(self, actions):
        obs = []
        p, w, h = self.params, self.track.width, self.track.height
        for car, a in zip(self.cars, actions):
            if car.alive:
                apply_action(car, STUDY_ACTIONS[int(a)], p)
                move(car, self.kin.dirs[car.angle // p.turn_step], w, h)
                car.alive = not any(
                    self._is_wall(x, y) for x, y in corners(car, self.kin, p.turn_step)
                )
                car.radar = self._radars(car)
            obs.append(car.radar)
        return obs
