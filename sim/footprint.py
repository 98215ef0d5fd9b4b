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

from sim.car import Kinematics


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
