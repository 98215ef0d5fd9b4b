"""Radar: distances from the car's centre to the nearest wall along five directions.

A radar ray starts at the pixel holding the car's centre and steps one pixel at a time,
sampling ``(x0 + floor(L * dx), y0 + floor(L * dy))`` for ``L = 0, 1, ...`` until the sample is
a wall pixel or off the map; the reading is that ``L``, or ``radar_range`` when no wall is met
before it. This is the tutorial simulators' ray (they step 1 px up to 300 px and stop at the first
wall pixel), with the origin taken at the centre's pixel so that the reading is a property of the
pixel and heading alone.

That property is what makes the radar fast: headings are multiples of 15 degrees, so a ray has
only 24 possible directions, and a per-map table ``lengths[direction, y, x]`` built once with
numpy turns every radar read into a lookup (``RadarTable``). ``build_ray_lengths`` builds one
direction from the wall's edge pixels (about a second for all 24 of a 1920 x 1080 map);
``sweep_ray_lengths``, the straightforward sweep over every pixel and length, and
``cast_ray_reference``, the per-pixel ``Surface.get_at`` loop, are kept as the oracles it is
tested against (``cast_ray_reference`` is also the benchmark's baseline).

Without numba, tables are cached on disk (``sim.cache``), lossless and compressed (about 7 MB
for a bundled map, where the table is 100 MB in memory); with numba they are rebuilt, which
is quicker than compressing and reading them back (``RadarTable.for_track``).

Implements: the study, "Car Configuration" (five radars at -90, -45, 0, 45, 90 degrees).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from sim import cache as disk
from sim import table_kernels
from sim.car import heading_index, unit_vector

FORMAT_VERSION = 2
"""Version of the cached table's form (1 was a bare .npy); part of the cache key."""


def ray_offsets(angle_deg: float, radar_range: int) -> list[tuple[int, int]]:
    """Pixel offsets ``(floor(L dx), floor(L dy))`` of a ray's samples, ``L = 0..range-1``."""
    dx, dy = unit_vector(angle_deg)
    return [(math.floor(L * dx), math.floor(L * dy)) for L in range(radar_range)]


def _padded(wall: np.ndarray, pad: int) -> np.ndarray:
    """``wall`` inside a border of ``pad`` wall pixels: off-map samples count as walls."""
    h, w = wall.shape
    padded = np.ones((h + 2 * pad, w + 2 * pad), dtype=bool)
    padded[pad : pad + h, pad : pad + w] = wall
    return padded


def build_ray_lengths(
    wall: np.ndarray,
    angle_deg: float,
    radar_range: int,
    compiled: bool | None = None,
    edges: WallEdges | None = None,
) -> np.ndarray:
    """Ray length from every pixel along one direction, as a (height, width) uint16 array.

    Equal to ``sweep_ray_lengths``, pixel for pixel (see ``first_hits`` for how, and for
    ``compiled`` and ``edges``).
    """
    return first_hits(wall, ray_offsets(angle_deg, radar_range), compiled, edges)


WallEdges = dict[tuple[int, int], tuple[np.ndarray, np.ndarray]]
"""``entered_walls`` of one wall mask by step, kept to share between rays of several
directions (``first_hits``' ``edges``)."""


def first_hits(
    wall: np.ndarray,
    offsets: list[tuple[int, int]],
    compiled: bool | None = None,
    edges: WallEdges | None = None,
) -> np.ndarray:
    """For every pixel ``p``, the first ``L`` with ``wall[p + offsets[L]]`` (off-map counts as
    wall), or ``len(offsets)`` if none; uint16. ``offsets`` is a ray: ``offsets[0] == (0, 0)``
    and consecutive offsets differ by at most one pixel on each axis.

    It visits only the pixels where a ray can end. A ray from a non-wall pixel ends at the
    first wall sample ``q = p + o(L)``, and the sample before it, ``p + o(L - 1)``, is not a
    wall: so ``q`` is a wall pixel whose neighbour ``q - s`` is not, where
    ``s = o(L) - o(L - 1)`` is the ray's step at ``L`` (one of at most three unit steps for a
    straight ray; ``entered_walls``). Each such edge pixel marks the pixel ``q - o(L)`` whose
    ray meets it at length ``L``; marking from the longest ``L`` down lets the shortest one
    win, as the first hit must. Steps with ``s = (0, 0)`` (a sample repeated) and ``L = 0``
    (the pixel itself) can never be a first hit from a non-wall pixel and are skipped; wall
    pixels get 0.

    Args:
        wall: the wall mask, (height, width) bool.
        offsets: the ray's pixel offsets ``o(L)``, ``L = 0, 1, ...``.
        compiled: mark in one compiled loop (``sim.table_kernels.first_hits``, the same
            marks, equal bit for bit) rather than in numpy, which is the reference. Default:
            when numba is installed.
        edges: a dict in which the edge pixels of ``wall`` are kept by step: the rays of all
            24 directions share their 8 possible steps, so a table's build passes one dict
            to every direction's call.
    """
    edges = {} if edges is None else edges
    h, w = wall.shape
    marks = []  # (L, step) from the longest L down
    for L in range(len(offsets) - 1, 0, -1):
        (ox, oy), (px, py) = offsets[L], offsets[L - 1]
        step = (ox - px, oy - py)
        if step == (0, 0):
            continue
        if step not in edges:
            edges[step] = entered_walls(wall, step)
        marks.append((L, step))
    if table_kernels.use_compiled(compiled):
        if _compilable(offsets, edges):
            out = np.empty(wall.shape, dtype=np.uint16)
            _first_hits_compiled(out, wall, offsets, edges, len(offsets))
            return out
    pad = max((max(abs(ox), abs(oy)) for ox, oy in offsets), default=0) + 1
    rows, cols = h + 2 * pad, w + 2 * pad
    lengths = np.full(rows * cols, len(offsets), dtype=np.uint16)
    flat: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
    for L, step in marks:
        if step not in flat:
            ys, xs = edges[step]
            q = (ys + pad) * cols + (xs + pad)  # flat indices into the map padded by pad
            flat[step] = q, np.empty_like(q)
        q, target = flat[step]
        ox, oy = offsets[L]
        np.subtract(q, oy * cols + ox, out=target)
        lengths[target] = L
    lengths = lengths.reshape(rows, cols)[pad : pad + h, pad : pad + w]
    lengths[wall] = 0
    return lengths


def entered_walls(wall: np.ndarray, step: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The wall (or off-map) pixels ``q`` within one pixel of the map whose neighbour
    ``q - step`` is not a wall: their map coordinates ``(ys, xs)`` (from -1 to the height or
    width; int64)."""
    sx, sy = step
    ring = _padded(wall, 2)  # edges (off-map ones too) lie within one pixel of the map
    n_rows, n_cols = ring.shape
    entered = ring[1:-1, 1:-1] & ~ring[1 - sy : n_rows - 1 - sy, 1 - sx : n_cols - 1 - sx]
    r, c = np.divmod(np.flatnonzero(entered), n_cols - 2)
    return r - 1, c - 1  # entered[0, 0] is map pixel (-1, -1)


def first_hits_into(
    out: np.ndarray,
    wall: np.ndarray,
    offsets: list[tuple[int, int]],
    fill: int | None = None,
    compiled: bool | None = None,
    edges: WallEdges | None = None,
) -> None:
    """``first_hits`` written into ``out``, a (height, width) plane of a table, with ``fill``
    (default ``len(offsets)``) where no sample is a wall: how ``RadarTable.build`` and
    ``sim.footprint.build_clearance_table`` fill their planes without a temporary table each.
    """
    n = len(offsets)
    fill = n if fill is None else fill
    edges = {} if edges is None else edges
    if table_kernels.use_compiled(compiled):
        for L in range(1, n):
            step = (offsets[L][0] - offsets[L - 1][0], offsets[L][1] - offsets[L - 1][1])
            if step != (0, 0) and step not in edges:
                edges[step] = entered_walls(wall, step)
        if _compilable(offsets, edges):
            _first_hits_compiled(out, wall, offsets, edges, fill)
            return
    lengths = first_hits(wall, offsets, False, edges)
    out[...] = lengths if fill == n else np.where(lengths == n, fill, lengths)


def _compilable(offsets, edges: WallEdges) -> bool:
    """Does ``sim.table_kernels.first_hits`` take this ray? (unit steps; lengths fit uint16)"""
    return all(max(abs(sx), abs(sy)) <= 1 for sx, sy in edges) and len(offsets) < 2**16


def _first_hits_compiled(out, wall: np.ndarray, offsets, edges: WallEdges, fill: int) -> None:
    """``first_hits`` by ``sim.table_kernels.first_hits``, into ``out``: the edges of the 8
    unit steps packed into one array, ``starts[s]:starts[s + 1]`` for step
    ``s = (sy + 1) * 3 + sx + 1``."""
    xs, ys = (np.array([o[axis] for o in offsets], dtype=np.int64) for axis in (0, 1))
    empty = np.zeros(0, dtype=np.int64)
    parts = [edges.get((s % 3 - 1, s // 3 - 1), (empty, empty)) for s in range(9)]
    starts = np.cumsum([0] + [len(e[0]) for e in parts])
    edge_y = np.concatenate([e[0] for e in parts])
    edge_x = np.concatenate([e[1] for e in parts])
    wall = np.ascontiguousarray(wall, dtype=bool)
    if not out.flags.c_contiguous:  # the kernel writes a flat view of its output
        plane = np.empty(out.shape, dtype=out.dtype)
        table_kernels.first_hits(wall, xs, ys, edge_y, edge_x, starts, plane, fill)
        out[...] = plane
        return
    table_kernels.first_hits(wall, xs, ys, edge_y, edge_x, starts, out, fill)


def sweep_ray_lengths(wall: np.ndarray, angle_deg: float, radar_range: int) -> np.ndarray:
    """The straightforward table of one direction (the reference for ``build_ray_lengths``).

    Works backwards over ``L``: a pixel whose ``L``-th sample is a wall gets ``L``, so after the
    sweep each pixel holds its *first* hit. Off-map samples count as walls (the map is padded).
    """
    h, w = wall.shape
    pad = radar_range + 1
    padded = _padded(wall, pad)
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
    degrees: about 100 MB in memory for a 1920x1080 map with 24 directions, built in about a
    second (compiled) and, when built with numpy, cached on disk (``sim.cache``) keyed by the
    wall mask's content.
    """

    def __init__(self, lengths: np.ndarray, turn_step: int, radar_range: int):
        self.lengths = lengths
        self.turn_step = turn_step
        self.radar_range = radar_range
        self.n_directions, self.height, self.width = lengths.shape
        self.flat = lengths.reshape(-1)

    @classmethod
    def build(
        cls,
        wall: np.ndarray,
        turn_step: int = 15,
        radar_range: int = 300,
        progress: Callable[[int, int], None] | None = None,
    ) -> RadarTable:
        """Build the table; ``progress(done, total)`` is called after each direction."""
        n = 360 // turn_step
        lengths = np.empty((n,) + wall.shape, dtype=np.uint16)
        edges: WallEdges = {}  # shared by the directions: at most 8 steps in all
        for k in range(n):
            first_hits_into(lengths[k], wall, ray_offsets(k * turn_step, radar_range), edges=edges)
            if progress is not None:
                progress(k + 1, n)
        return cls(lengths, turn_step, radar_range)

    @classmethod
    def for_track(
        cls,
        wall: np.ndarray,
        turn_step: int = 15,
        radar_range: int = 300,
        cache: bool | None = None,
        label: str = "",
    ) -> RadarTable:
        """The table for a wall mask: from memory, then the disk cache (when ``cache``), else
        built (with a progress line on stderr naming ``label``) and cached.

        ``cache`` None (the default) is ``disk_cached()``: the disk cache holds the table only
        when it is built with numpy. The compiled build of a 1920 x 1080 map (about 0.6 s)
        costs less than compressing its 100 MB (about 0.8 s) and reading them back (about
        0.5 s), so with numba the table is rebuilt in each process that needs it.
        """
        cache = disk_cached() if cache is None else cache
        key = table_key(wall, turn_step, radar_range)
        if key in _MEMORY:
            return _MEMORY[key]
        table = _load_cached(key, wall, turn_step, radar_range) if cache else None
        if table is None:
            with disk.BuildProgress(f"radar table{' for ' + label if label else ''}") as progress:
                table = cls.build(wall, turn_step, radar_range, progress)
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
        return float(self.lengths[heading_index(angle, self.turn_step), iy, ix])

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


def disk_cached() -> bool:
    """Do radar tables go to the disk cache by default? Only when the build is numpy's
    (numba not installed, or ``NEATQ_NUMBA=0``); see ``RadarTable.for_track``."""
    return not table_kernels.use_compiled(None)


def table_key(wall: np.ndarray, turn_step: int, radar_range: int) -> str:
    """The cache name of a table: the wall's content, the parameters and the format version."""
    digest = disk.content_key(wall, turn_step, radar_range)
    return f"radar-{digest}-t{turn_step}-r{radar_range}-v{FORMAT_VERSION}"


def cache_dir() -> Path | None:
    """Where tables are cached (see ``sim.cache.cache_dir``)."""
    return disk.cache_dir()


def _load_cached(key: str, wall: np.ndarray, turn_step: int, radar_range: int):
    shape = (360 // turn_step, *wall.shape)
    arrays = disk.load(key, {"lengths": (shape, np.uint16)})
    if arrays is None:
        return None
    lengths = arrays["lengths"]
    if lengths.size and lengths.max() > radar_range:
        return None  # readings past the range: not a table of these parameters
    return RadarTable(lengths, turn_step, radar_range)


def _save_cached(key: str, lengths: np.ndarray) -> None:
    disk.save(key, {"lengths": lengths})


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
