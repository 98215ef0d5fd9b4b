"""A course: a track made ready for driving, with the lookup tables every car on it reads.

Building the tables (radar ray lengths for 24 headings, the footprint crash table) takes a few
seconds for a 1920 x 1080 map, so a course is built once per track and car parameters and shared
by every ``RaceEnv`` and ``BatchRace`` on it (a small in-process cache; the radar table is also
cached on disk, see ``sim.radar``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.car import CarParams, Kinematics
from sim.footprint import build_crash_table
from sim.radar import RadarTable
from sim.spaces import Box
from sim.track import Track

_CACHE: dict[tuple, Course] = {}
_CACHE_LIMIT = 8


@dataclass(frozen=True, eq=False)
class Course:
    """Track + car parameters + the tables derived from them."""

    track: Track
    params: CarParams
    kinematics: Kinematics
    crash_table: np.ndarray
    radar: RadarTable

    @classmethod
    def build(
        cls, track: Track, params: CarParams | None = None, radar_table: RadarTable | None = None
    ) -> Course:
        """The course for ``track`` and ``params``: from the cache, or built and cached."""
        params = params or CarParams()
        key = (track.image_path, track.json_path, track.wall_color, track.start, params)
        if radar_table is None and key in _CACHE:
            return _CACHE[key]
        kinematics = Kinematics.of(params)
        radar = radar_table or RadarTable.for_track(
            track.wall, params.turn_step, params.radar_range
        )
        course = cls(track, params, kinematics, build_crash_table(track.wall, kinematics), radar)
        if radar_table is None:
            while len(_CACHE) >= _CACHE_LIMIT:
                _CACHE.pop(next(iter(_CACHE)))
            _CACHE[key] = course
        return course

    def observation_space(self) -> Box:
        """The radars' box: ``len(radar_angles)`` readings in [0, radar_range], float32."""
        n = len(self.params.radar_angles)
        high = np.full(n, self.params.radar_range, np.float32)
        return Box(np.zeros(n, np.float32), high)
