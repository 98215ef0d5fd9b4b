"""A course: a track made ready for driving, with the lookup tables every car on it reads.

Building the tables (radar ray lengths for 24 headings, the crash clearance table, the
centre line's arc-length map) takes a few seconds for a 1920 x 1080 map, so a course is built
once per track and car parameters and shared by every ``RaceEnv`` and ``BatchRace`` on it (a
small in-process cache), and the tables are cached on disk between runs (``sim.cache``: the
radar table under its own key, the clearance and arc-length tables under the course's).
"""

from __future__ import annotations

import hashlib
import math
import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from sim import cache
from sim.car import CarParams, Kinematics
from sim.centreline import arc_length_map, centre_line, fill_unmapped, lap_length, wrapped_delta
from sim.footprint import build_clearance_table, build_crash_table, corner_clearance
from sim.laps import Segment, forward_finish_line
from sim.radar import RadarTable, disk_cached, table_key
from sim.spaces import Box
from sim.track import Track
from sim.track_loading import load_track

_CACHE: dict[tuple, Course] = {}
"""The courses built in this process, least recently used first (``Course.build``)."""

CACHE_MB_VARIABLE = "NEATQ_COURSE_CACHE_MB"
DEFAULT_CACHE_MB = 4096
"""How many MB of courses one process keeps (``NEATQ_COURSE_CACHE_MB`` changes it): a 1920 x
1080 map's course is about 300 MB, so the default holds the 11 tracks of the ``aspects`` set
or the 12 of the challenge set, which every run of a comparison tests on in turn (a smaller
cache evicts each course just before it is needed again)."""

ARC_REACH = 100.0
"""Pixels within this distance of the centre line get their arc length directly; farther road
pixels get it spread from their neighbours (``sim.centreline.fill_unmapped``)."""

FORMAT_VERSION = 1
"""Version of the cached clearance and arc-length tables; part of their cache key."""


def cache_limit_bytes() -> int:
    """The course cache's size limit, from ``NEATQ_COURSE_CACHE_MB`` (``sim.cache``'s reading
    of a size in MB: a clear error when it is not a non-negative number)."""
    return cache.megabytes_from_env(CACHE_MB_VARIABLE, DEFAULT_CACHE_MB)


def course_bytes(course: Course) -> int:
    """The memory a course's tables take."""
    return int(course.radar.lengths.nbytes + course.clearance.nbytes + course.arc.nbytes)


def keep(key: tuple, course: Course) -> None:
    """Cache ``course`` as the most recently used, evicting the least recently used ones
    until the cache is within ``cache_limit_bytes`` (the newest is kept whatever its size)."""
    _CACHE[key] = course
    limit = cache_limit_bytes()
    while len(_CACHE) > 1 and sum(course_bytes(c) for c in _CACHE.values()) > limit:
        _CACHE.pop(next(iter(_CACHE)))


@dataclass(frozen=True, eq=False)
class Course:
    """Track + car parameters + the tables derived from them.

    Attributes:
        clearance: ``clearance[k, y, x]`` (uint8), see ``sim.footprint``: 0 where a car centred
            in (x, y) at heading k crashes; with ``crash_test="swept"`` also how far it can
            drive ahead.
        radar: the radar ray lengths.
        centre: the closed centre line (N, 2) from the finish line in driving order.
        arc: ``arc[y, x]`` (float32), the arc length of each road pixel along ``centre``.
        lap_length: the centre line's length, px: what one lap's progress adds up to.
        finish: the finish line, ordered so forward crossings are positive (``sim.laps``).
        checkpoint_arc: each checkpoint's arc length less its radius: how far into the lap a
            car must have come, forwards, for it to count.
    """

    track: Track
    params: CarParams
    kinematics: Kinematics
    clearance: np.ndarray
    radar: RadarTable
    centre: np.ndarray
    arc: np.ndarray
    lap_length: float
    finish: Segment
    checkpoint_arc: tuple[float, ...]

    @classmethod
    def build(
        cls, track: Track, params: CarParams | None = None, radar_table: RadarTable | None = None
    ) -> Course:
        """The course for ``track`` and ``params``: from the cache, or built and cached."""
        params = params or CarParams()
        geometry = (track.start, track.checkpoints, track.finish_line, track.centre_line)
        key = (_wall_digest(track.wall), *geometry, params)
        if radar_table is None and key in _CACHE:
            _CACHE[key] = _CACHE.pop(key)  # now the most recently used
            return _CACHE[key]
        kinematics = Kinematics.of(params)
        radar = radar_table or RadarTable.for_track(
            track.wall, params.turn_step, params.radar_range, label=track.name
        )
        centre = centre_line(track)
        clearance, arc = course_tables(track, params, kinematics, centre)
        length = lap_length(centre)
        checkpoint_arc = tuple(float(_arc_at(arc, c.x, c.y)) - c.radius for c in track.checkpoints)
        finish = forward_finish_line(track.finish_line, centre)
        tables = (clearance, radar, centre, arc, length, finish, checkpoint_arc)
        course = cls(track, params, kinematics, *tables)
        if radar_table is None:
            keep(key, course)
        return course

    @cached_property
    def crash_table(self) -> np.ndarray:
        """``crash_table[k, y, x]``: True where a car centred in (x, y) at heading k is on a
        wall (its body for ``"swept"``, a corner for ``"corners"``)."""
        return self.clearance == 0

    def is_clear(self, x: float, y: float, angle: int) -> bool:
        """Can a car stand with its centre at (x, y), heading ``angle``, without crashing?"""
        ix, iy = math.floor(x), math.floor(y)
        if not (0 <= ix < self.track.width and 0 <= iy < self.track.height):
            return False
        if angle % self.params.turn_step:
            return False
        return bool(self.clearance[self.heading_index(angle), iy, ix] > 0)

    def heading_index(self, angle: int) -> int:
        """The index ``k`` of heading ``angle`` (degrees, a multiple of ``turn_step``)."""
        return self.params.heading_index(angle)

    def start_arc(self, x: float, y: float) -> float:
        """The lap coordinate of a start at (x, y): its arc length wrapped into [-L/2, L/2)."""
        return float(wrapped_delta(0.0, _arc_at(self.arc, x, y), self.lap_length))

    def ceiling_steps(self, laps: int) -> float:
        """Steps the ceiling driver (the centre line at top speed) needs for ``laps`` laps."""
        return laps * self.lap_length / self.params.max_speed

    def observation_space(self) -> Box:
        """The radars' box: ``len(radar_angles)`` readings in [0, radar_range], float32."""
        n = len(self.params.radar_angles)
        high = np.full(n, self.params.radar_range, np.float32)
        return Box(np.zeros(n, np.float32), high)


def course_tables(
    track: Track, params: CarParams, kinematics: Kinematics, centre: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The clearance table and the arc-length map of a course: from the disk cache (keyed by
    the wall mask, the car parameters and the centre line), else built and cached."""
    key = course_key(track, params, centre)
    h, w = track.wall.shape
    expected = {
        "clearance": ((params.n_headings, h, w), np.uint8),
        "arc": ((h, w), np.float32),
    }
    tables = cache.load(key, expected)
    if tables is not None:
        return tables["clearance"], tables["arc"]
    with cache.BuildProgress(f"crash and progress tables for {track.name}"):
        if params.crash_test == "swept":
            reach = params.max_speed + 1
            clearance = build_clearance_table(track.wall, kinematics, params.size, reach)
        else:
            clearance = corner_clearance(build_crash_table(track.wall, kinematics))
        arc = arc_length_map(centre, track.width, track.height, ARC_REACH)
        fill_unmapped(arc, track.wall)
    cache.save(key, {"clearance": clearance, "arc": arc})
    return clearance, arc


def course_key(track: Track, params: CarParams, centre: np.ndarray) -> str:
    """The disk-cache name of a course's clearance and arc-length tables (``course_tables``):
    the wall mask's content, the car parameters, the centre line and the format version."""
    return f"course-{cache.content_key(track.wall, params, centre, ARC_REACH)}-v{FORMAT_VERSION}"


def warm_tables(names: Sequence[str], params: CarParams | None = None, jobs: int = 1) -> None:
    """Put the tables of the tracks ``names`` (bundled names or JSON paths) that the disk
    cache keeps into it, ``jobs`` tracks at a time, so that every later process reads them.

    Those are the clearance and arc-length tables (``course_tables``), and the radar table
    only when it is built with numpy (``sim.radar.disk_cached``: with numba each process
    rebuilds it, which is quicker than reading it). With ``jobs`` > 1 the tracks are built in
    that many fresh ("spawn") worker processes, each with its progress lines on stderr: the
    wall time falls, the CPU time does not. Nothing is built when the disk cache is off, and
    no worker starts for a track whose tables the cache holds already (``is_warm``): for two
    cached bundled maps and ``jobs=2`` the two workers cost 4.8-5.6 s of CPU (children
    included, 3 runs) to find them there, against 1.7 s for this process's check.
    """
    if cache.cache_dir() is None:
        return
    names = [name for name in names if not is_warm(name, params)]
    if jobs <= 1 or len(names) <= 1:
        for name in names:
            _warm_one(name, params)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(min(jobs, len(names)), mp_context=context) as pool:
        for _ in pool.map(_warm_one, names, [params] * len(names)):
            pass  # a worker's error is raised here


def is_warm(name: str, params: CarParams | None = None) -> bool:
    """Does the disk cache hold every table of track ``name`` that ``warm_tables`` puts there
    (by file name: the tables' content is checked when they are read)?"""
    track = load_track(name, params)
    params = params or CarParams()
    radar = table_key(track.wall, params.turn_step, params.radar_range)
    if disk_cached() and not cache.has(radar):
        return False
    return cache.has(course_key(track, params, centre_line(track)))


def _warm_one(name: str, params: CarParams | None) -> None:
    """``warm_tables`` for one track, in this process."""
    track = load_track(name, params)
    params = params or CarParams()
    if disk_cached():
        RadarTable.for_track(track.wall, params.turn_step, params.radar_range, label=track.name)
    course_tables(track, params, Kinematics.of(params), centre_line(track))


def _wall_digest(wall: np.ndarray) -> str:
    """A content key for a wall mask: two tracks with the same pixels share their tables."""
    return hashlib.sha1(np.packbits(wall).tobytes() + repr(wall.shape).encode()).hexdigest()


def _arc_at(arc: np.ndarray, x: float, y: float) -> float:
    value = arc[math.floor(y), math.floor(x)]
    return 0.0 if np.isnan(value) else float(value)
