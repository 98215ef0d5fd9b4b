"""Radar: distances from the car's centre to the nearest wall along five directions.

A radar ray starts at the pixel holding the car's centre and steps one pixel at a time,
sampling ``(x0 + floor(L * dx), y0 + floor(L * dy))`` for ``L = 0, 1, ...`` until the sample is
a wall pixel or off the map; the reading is that ``L``, or ``radar_range`` when no wall is met
before it. This is the tutorial simulators' ray (they step 1 px up to 300 px and stop at the first
wall pixel), with the origin taken at the centre's pixel so that the reading is a property of the
pixel and heading alone.

That property is what makes the radar fast: headings are multiples of 15 degrees, so a ray has
only 24 possible directions, and a per-map table ``lengths[direction, y, x]`` built once with
numpy turns every radar read into a lookup (``RadarTable``). ``cast_ray_reference`` is the
straightforward per-pixel ``Surface.get_at`` loop, kept as the oracle the table is tested
against and as the benchmark's baseline.

Implements: the study, "Car Configuration" (five radars at -90, -45, 0, 45, 90 degrees).
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numpy as np

from sim.car import unit_vector
from sim.fileio import atomic_path


def ray_offsets(angle_deg: float, radar_range: int) -> list[tuple[int, int]]:
    """Pixel offsets ``(floor(L dx), floor(L dy))`` of a ray's samples, ``L = 0..range-1``."""
    dx, dy = unit_vector(angle_deg)
    return [(math.floor(L * dx), math.floor(L * dy)) for L in range(radar_range)]


def build_ray_lengths(wall: np.ndarray, angle_deg: float, radar_range: int) -> np.ndarray:
    """Ray length from every pixel along one direction, as a (height, width) uint16 array.

    Works backwards over ``L``: a pixel whose ``L``-th sample is a wall gets ``L``, so after the
    sweep each pixel holds its *first* hit. Off-map samples count as walls (the map is padded).
    """
    h, w = wall.shape
    pad = radar_range + 1
    padded = np.ones((h + 2 * pad, w + 2 * pad), dtype=bool)
    padded[pad : pad + h, pad : pad + w] = wall
    lengths = np.full((h, w), radar_range, dtype=np.uint16)
    offsets = ray_offsets(angle_deg, radar_range)
    for L in range(radar_range - 1, -1, -1):
        ox, oy = offsets[L]
        hit = padded[pad + oy : pad + oy + h, pad + ox : pad + ox + w]
        np.copyto(lengths, L, where=hit)
    return lengths


class RadarTable:
    """Ray lengths for every pixel and every heading direction of one track.

    ``lengths[k, y, x]`` is the radar reading from pixel (x, y) along heading ``k * turn_step``
    degrees. About 100 MB for a 1920x1080 map with 24 directions; built in a few seconds and
    cached on disk (see ``cache_dir``) keyed by the wall mask's content.
    """

    def __init__(self, lengths: np.ndarray, turn_step: int, radar_range: int):
        self.lengths = lengths
        self.turn_step = turn_step
        self.radar_range = radar_range
        self.n_directions, self.height, self.width = lengths.shape
        self.flat = lengths.reshape(-1)

    @classmethod
    def build(cls, wall: np.ndarray, turn_step: int = 15, radar_range: int = 300) -> RadarTable:
        n = 360 // turn_step
        lengths = np.empty((n,) + wall.shape, dtype=np.uint16)
        for k in range(n):
            lengths[k] = build_ray_lengths(wall, k * turn_step, radar_range)
        return cls(lengths, turn_step, radar_range)

    @classmethod
    def for_track(
        cls, wall: np.ndarray, turn_step: int = 15, radar_range: int = 300, cache: bool = True
    ) -> RadarTable:
        """The table for a wall mask: from memory, then the disk cache, else built and cached."""
        key = _table_key(wall, turn_step, radar_range)
        if key in _MEMORY:
            return _MEMORY[key]
        table = _load_cached(key, turn_step, radar_range) if cache else None
        if table is None:
            table = cls.build(wall, turn_step, radar_range)
            if cache:
                _save_cached(key, table.lengths)
        while len(_MEMORY) >= _MEMORY_LIMIT:  # tables are ~100 MB each: keep a few
            _MEMORY.pop(next(iter(_MEMORY)))
        _MEMORY[key] = table
        return table

    def read(self, x: float, y: float, angle: int) -> float:
        """One reading from the pixel holding (x, y) along absolute heading ``angle``."""
        ix, iy = math.floor(x), math.floor(y)
        if ix < 0 or iy < 0 or ix >= self.width or iy >= self.height:
            return 0.0
        k = (angle % 360) // self.turn_step
        return float(self.lengths[k, iy, ix])

    def read_all(self, x: float, y: float, directions) -> list[float]:
        """Readings from the pixel holding (x, y) along direction indices ``directions``."""
        ix, iy = math.floor(x), math.floor(y)
        if ix < 0 or iy < 0 or ix >= self.width or iy >= self.height:
            return [0.0] * len(directions)
        base = iy * self.width + ix
        plane = self.height * self.width
        flat = self.flat
        return [float(flat[k * plane + base]) for k in directions]


_MEMORY: dict[str, RadarTable] = {}
_MEMORY_LIMIT = 8


def _table_key(wall: np.ndarray, turn_step: int, radar_range: int) -> str:
    digest = hashlib.sha1(np.packbits(wall).tobytes() + repr(wall.shape).encode()).hexdigest()
    return f"{digest[:20]}-t{turn_step}-r{radar_range}-v1"


def cache_dir() -> Path | None:
    """Where radar tables are cached: ``$NEATQ_CACHE_DIR``, else ``~/.cache/neat-vs-qlearning``.

    Set ``NEATQ_CACHE_DIR=off`` to disable the disk cache.
    """
    env = os.environ.get("NEATQ_CACHE_DIR")
    if env == "off":
        return None
    return Path(env) if env else Path.home() / ".cache" / "neat-vs-qlearning"


def _load_cached(key: str, turn_step: int, radar_range: int) -> RadarTable | None:
    folder = cache_dir()
    path = folder / f"radar-{key}.npy" if folder else None
    if path is None or not path.is_file():
        return None
    try:
        lengths = np.load(path, mmap_mode="r")
    except (OSError, ValueError):
        return None  # a corrupt cache file is rebuilt, never trusted
    if lengths.dtype != np.uint16 or lengths.ndim != 3 or lengths.shape[0] != 360 // turn_step:
        return None
    return RadarTable(np.asarray(lengths), turn_step, radar_range)


def _save_cached(key: str, lengths: np.ndarray) -> None:
    folder = cache_dir()
    if folder is None:
        return
    try:
        with atomic_path(folder / f"radar-{key}.npy") as tmp, open(tmp, "wb") as fh:
            np.save(fh, lengths)
    except OSError:
        pass  # the cache is an optimisation: a read-only home must not stop a run


def cast_ray_reference(surface, wall_color, x: float, y: float, angle: int, radar_range: int):
    """The straightforward radar: step 1 px at a time with ``Surface.get_at`` (the tutorial's way).

    Returns the ray length ``L`` of the first wall (or off-map) sample, or ``radar_range``.
    """
    x0, y0 = math.floor(x), math.floor(y)
    dx, dy = unit_vector(angle)
    width, height = surface.get_size()
    wall = tuple(wall_color)
    for L in range(radar_range):
        px, py = x0 + math.floor(L * dx), y0 + math.floor(L * dy)
        if px < 0 or py < 0 or px >= width or py >= height:
            return float(L)
        if tuple(surface.get_at((px, py)))[:3] == wall:
            return float(L)
    return float(radar_range)
