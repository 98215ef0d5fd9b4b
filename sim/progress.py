"""Lap progress: checkpoints in driving order, then the finish line.

A checkpoint counts when the car's centre is inside its circle *and* it is the next one in
driving order; a lap counts when the centre's path over one step crosses the finish line after
the last checkpoint, and the count starts again at checkpoint 0 (the car keeps circling).

Each rule is written twice, once for one car (plain floats) and once for arrays of cars, with the
same arithmetic in the same order, so that ``RaceEnv`` and ``BatchRace`` agree bit for bit.

Implements: the study, "Simulator" (checkpoints and finish line).
"""

from __future__ import annotations

import numpy as np


def _orient(ax, ay, bx, by, cx, cy):
    """Twice the signed area of triangle abc (> 0 when c is left of a->b in math axes)."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def crosses_segment(ax, ay, bx, by, p, q) -> bool:
    """Does the path a->b cross segment p-q? Touching counts at b but not at a, so a path that
    ends on the line counts once and the next step, starting there, does not count again."""
    (px, py), (qx, qy) = p, q
    d1 = _orient(px, py, qx, qy, ax, ay)
    d2 = _orient(px, py, qx, qy, bx, by)
    d3 = _orient(ax, ay, bx, by, px, py)
    d4 = _orient(ax, ay, bx, by, qx, qy)
    return ((d1 > 0 and d2 <= 0) or (d1 < 0 and d2 >= 0)) and d3 * d4 <= 0


def crosses_segment_batch(ax, ay, bx, by, p, q) -> np.ndarray:
    """Vector form of ``crosses_segment`` over arrays of paths."""
    (px, py), (qx, qy) = p, q
    d1 = _orient(px, py, qx, qy, ax, ay)
    d2 = _orient(px, py, qx, qy, bx, by)
    d3 = _orient(ax, ay, bx, by, px, py)
    d4 = _orient(ax, ay, bx, by, qx, qy)
    side = ((d1 > 0) & (d2 <= 0)) | ((d1 < 0) & (d2 >= 0))
    return side & (d3 * d4 <= 0)


def in_checkpoint(x, y, cx, cy, radius) -> bool:
    """Is point (x, y) inside the circle (cx, cy, radius)? (boundary included)"""
    dx, dy = x - cx, y - cy
    return dx * dx + dy * dy <= radius * radius
