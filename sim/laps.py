"""Laps: checkpoints in driving order, a finish line crossed forwards, and signed progress.

The rules, for one car:

* **Progress.** Every step's signed progress is the change of the car's arc length along the
  centre line (``sim.centreline``): + when driving the lap's way, - when driving backwards.
  ``lap_progress`` sums it from the lap's start (the start pose's arc length, wrapped into
  [-L/2, L/2) so a start just before the finish line counts as "not yet started").
* **Checkpoints.** A checkpoint counts when the car's centre is inside its circle, it is the next
  one in driving order, *and* the car got there forwards: ``lap_progress`` has reached the
  checkpoint's own arc length less its radius. A car driving the wrong way round never
  collects one.
* **Laps.** A lap counts when the centre's path over one step crosses the finish line
  *forwards* (from behind the line to in front of it, "forwards" being the centre line's
  direction there) after the last checkpoint; the count starts again at checkpoint 0 and
  ``lap_progress`` drops by one lap length.

Each rule is written twice, for one car (plain floats) and for arrays of cars, with the same
arithmetic in the same order, so that ``RaceEnv`` and ``BatchRace`` agree bit for bit.

Implements: the study, "Simulator" (checkpoints and finish line), made directional.
"""

from __future__ import annotations

import numpy as np

Segment = tuple[tuple[float, float], tuple[float, float]]


def _orient(ax, ay, bx, by, cx, cy):
    """Twice the signed area of triangle abc (> 0 when c is left of a->b in math axes)."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def forward_finish_line(finish: Segment, line: np.ndarray) -> Segment:
    """The finish line's end points ordered so that the lap's direction (the centre line's first
    segment) points to the *positive* side of ``p -> q``: a forward crossing goes from
    ``orient < 0`` to ``orient >= 0``."""
    (px, py), (qx, qy) = finish
    ax, ay = line[0]
    bx, by = line[min(5, len(line) - 1)]
    ahead = _orient(px, py, qx, qy, px + (bx - ax), py + (by - ay))
    return ((px, py), (qx, qy)) if ahead > 0 else ((qx, qy), (px, py))


def crosses_forwards(ax, ay, bx, by, p, q) -> bool:
    """Does the path a->b cross segment p-q forwards (``p``, ``q`` from
    ``forward_finish_line``)? Ending on the line counts, starting on it does not, so a path that
    stops on the line counts once."""
    (px, py), (qx, qy) = p, q
    d1 = _orient(px, py, qx, qy, ax, ay)
    d2 = _orient(px, py, qx, qy, bx, by)
    d3 = _orient(ax, ay, bx, by, px, py)
    d4 = _orient(ax, ay, bx, by, qx, qy)
    return d1 < 0 and d2 >= 0 and d3 * d4 <= 0


def crosses_forwards_batch(ax, ay, bx, by, p, q) -> np.ndarray:
    """Vector form of ``crosses_forwards`` over arrays of paths."""
    (px, py), (qx, qy) = p, q
    d1 = _orient(px, py, qx, qy, ax, ay)
    d2 = _orient(px, py, qx, qy, bx, by)
    d3 = _orient(ax, ay, bx, by, px, py)
    d4 = _orient(ax, ay, bx, by, qx, qy)
    return (d1 < 0) & (d2 >= 0) & (d3 * d4 <= 0)


def in_checkpoint(x, y, cx, cy, radius) -> bool:
    """Is point (x, y) inside the circle (cx, cy, radius)? (boundary included)"""
    dx, dy = x - cx, y - cy
    return dx * dx + dy * dy <= radius * radius
