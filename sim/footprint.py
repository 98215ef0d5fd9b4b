"""The crash test as a lookup: is a car whose centre is in pixel (x, y), heading ``k``, on a wall?

A car crashes when any of its four footprint corners lies on a wall pixel or off the map. The
corners are measured from the centre of the pixel that holds the car's centre, so a corner
of a car at heading ``k`` always sits at the same whole-pixel offset from that pixel:
``round(offset)`` (``floor(0.5 + offset)``). That makes the crash a property of the centre's
pixel and the heading alone, and one boolean table ``crashed[k, y, x]``, built once per track
and car size from shifted copies of the wall mask, answers it with a single lookup. Measuring
corners from the pixel centre instead of the exact sub-pixel centre moves them by at most
half a pixel.

Implements: the study, "Car Configuration" (a crash ends the episode) with the tutorial
simulators' four-corner footprint.
"""

from __future__ import annotations

import math

import numpy as np

from sim import table_kernels
from sim.car import Kinematics
from sim.radar import first_hits_into


def corner_pixel_offsets(kin: Kinematics) -> list[list[tuple[int, int]]]:
    """For each heading, the whole-pixel offsets of the four corners from the centre's pixel."""
    return [
        [(math.floor(0.5 + ox), math.floor(0.5 + oy)) for ox, oy in offsets]
        for offsets in kin.corner_offsets
    ]


def build_crash_table(wall: np.ndarray, kin: Kinematics) -> np.ndarray:
    """``crashed[k, y, x]``: True when a car centred in pixel (x, y) at heading k touches a wall.

    Off-map corners count as walls (the mask is padded with walls).
    """
    h, w = wall.shape
    offsets = corner_pixel_offsets(kin)
    pad = max(abs(v) for per_heading in offsets for xy in per_heading for v in xy) + 1
    padded = np.ones((h + 2 * pad, w + 2 * pad), dtype=bool)
    padded[pad : pad + h, pad : pad + w] = wall
    table = np.zeros((len(offsets), h, w), dtype=bool)
    for k, per_heading in enumerate(offsets):
        for ox, oy in per_heading:
            table[k] |= padded[pad + oy : pad + oy + h, pad + ox : pad + ox + w]
    return table


CLEAR = 255
"""``clearance`` value meaning "free for more than any step" (uint8's top)."""


def _shifted_or(
    mask: np.ndarray, offsets: list[tuple[int, int]], pad: int, compiled: bool | None = None
) -> np.ndarray:
    """``out[y, x]`` = OR of ``mask[y + oy, x + ox]`` over ``offsets`` (off-map = True).

    ``compiled`` (default: when numba is installed) ORs row by row in one compiled loop
    (``sim.table_kernels.shifted_or``, the same ORs); numpy, plane by plane, is the reference.
    """
    h, w = mask.shape
    padded = np.ones((h + 2 * pad, w + 2 * pad), dtype=bool)
    padded[pad : pad + h, pad : pad + w] = mask
    out = np.zeros((h, w), dtype=bool)
    if table_kernels.use_compiled(compiled):
        xs, ys = (np.array([o[axis] for o in offsets], dtype=np.int64) for axis in (0, 1))
        table_kernels.shifted_or(padded.view(np.uint8), xs, ys, pad, out.view(np.uint8))
        return out
    for ox, oy in offsets:
        out |= padded[pad + oy : pad + oy + h, pad + ox : pad + ox + w]
    return out


def segment_offsets(direction: tuple[float, float], start: float, stop: float):
    """Whole-pixel offsets ``round(t * direction)`` for t = start, start + 1, ..., stop."""
    dx, dy = direction
    n = int(math.floor(stop - start)) + 1
    ts = [start + i for i in range(n)] + [stop]
    return sorted({(math.floor(0.5 + t * dx), math.floor(0.5 + t * dy)) for t in ts})


def body_mask(
    wall: np.ndarray, kin: Kinematics, k: int, size: int, compiled: bool | None = None
) -> np.ndarray:
    """``True`` where a car centred in that pixel at heading ``k`` has its body on a wall.

    The body is the rectangle spanned by the four footprint corners (``size * cos 30`` long,
    ``size * sin 30`` wide), grown by one pixel on each side so that reading positions at the
    centre's pixel can never miss a wall pixel. It is the wall mask dilated by that rectangle:
    first along the car's width, then along its length (``compiled``: see ``_shifted_or``).
    """
    along = kin.dirs[k]
    across = (-along[1], along[0])
    half_len = 0.5 * size * math.cos(math.radians(30)) + 1.0
    half_wid = 0.5 * size * math.sin(math.radians(30)) + 1.0
    pad = int(math.ceil(max(half_len, half_wid))) + 2
    wide = _shifted_or(wall, segment_offsets(across, -half_wid, half_wid), pad, compiled)
    return _shifted_or(wide, segment_offsets(along, -half_len, half_len), pad, compiled)


def build_clearance_table(
    wall: np.ndarray, kin: Kinematics, size: int, reach: int, compiled: bool | None = None
) -> np.ndarray:
    """``clearance[k, y, x]`` (uint8): how far, in whole px, a car centred in pixel (x, y) at
    heading ``k`` can drive straight ahead before its body touches a wall (0: it touches one
    already; ``CLEAR`` when nothing is hit within ``reach`` px).

    The swept crash test: a step of ``speed`` px from that pixel crashes when
    ``clearance <= speed``. Samples are 1 px apart along the heading, through the body mask
    (``body_mask``), so a wall of any thickness, or a pointed tip, cannot slip between two of
    them: the body mask is at least the car's width thick. ``compiled`` (default: when numba
    is installed) runs the compiled loops of ``sim.table_kernels``, equal bit for bit.
    """
    if not 0 <= reach < CLEAR:
        raise ValueError(f"clearance reach must be in 0..{CLEAR - 1}, got {reach}")
    table = np.empty((len(kin.dirs),) + wall.shape, dtype=np.uint8)
    for k, (dx, dy) in enumerate(kin.dirs):
        ray = [(math.floor(L * dx), math.floor(L * dy)) for L in range(reach + 1)]
        body = body_mask(wall, kin, k, size, compiled)
        first_hits_into(table[k], body, ray, fill=CLEAR, compiled=compiled)
    return table


def corner_clearance(crash: np.ndarray) -> np.ndarray:
    """The study's four-corner crash table in clearance form: 0 on a crash, else ``CLEAR``.

    With ``crash_test="corners"`` only the end of each step is tested (``clearance == 0``)."""
    return np.where(crash, np.uint8(0), np.uint8(CLEAR))
