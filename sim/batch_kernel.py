"""``BatchRace``'s step as one loop over the running cars, compiled by numba when it is there.

For a population of a few hundred cars, a numpy step costs its number of numpy calls (about 40),
not its number of cars; compiled, the same step is one call. This module is the step of
``BatchRace._advance`` written car by car, with ``RaceEnv``'s arithmetic in ``RaceEnv``'s order
(``sim.car.apply_action`` and ``move`` through the same precomputed tables, the swept crash
test, the radars, ``sim.centreline.wrapped_delta``, ``sim.laps.in_checkpoint`` and
``crosses_forwards``), so that it moves every car exactly as the numpy step does (tested car
for car, bit for bit).

numba is optional (``pip install '.[fast]'``): ``AVAILABLE`` says whether it is installed
(and not switched off with ``NEATQ_NUMBA=0``); without it ``BatchRace`` uses its numpy step,
which stays the reference.

Implements: the study, "Simulator" and "Car Configuration", for a population at once.
"""

from __future__ import annotations

import math
import os
from typing import Any

numba: Any
try:
    import numba
except ImportError:  # the numpy step is used instead
    numba = None

AVAILABLE = numba is not None and os.environ.get("NEATQ_NUMBA", "1") != "0"
"""Can ``BatchRace`` use the compiled step? (numba installed, ``NEATQ_NUMBA`` not ``0``)"""


def _njit(fn):
    return numba.njit(cache=True, nogil=True)(fn) if numba is not None else fn


@_njit
def _orient(ax, ay, bx, by, cx, cy):
    """``sim.laps._orient``: twice the signed area of triangle abc."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@_njit
def _crosses_forwards(ax, ay, bx, by, px, py, qx, qy):
    """``sim.laps.crosses_forwards`` for the path a->b and the finish line p-q."""
    d1 = _orient(px, py, qx, qy, ax, ay)
    d2 = _orient(px, py, qx, qy, bx, by)
    d3 = _orient(ax, ay, bx, by, px, py)
    d4 = _orient(ax, ay, bx, by, qx, qy)
    return d1 < 0 and d2 >= 0 and d3 * d4 <= 0


@_njit
def advance(running, actions, t, state, tables, out):
    """Step the cars ``running`` (indices) with ``actions`` (one per running car) at step
    ``t``. ``state``, ``tables`` and ``out`` are tuples of arrays in the order
    ``BatchRace._kernel_args`` builds them; ``out`` receives, per running car, whether it
    crashed, gained a checkpoint, finished a lap, and its signed progress. Returns the number
    of laps finished in the step."""
    (motion, px, py, pixel, distance, arc, progress, lap_progress, next_cp, checkpoints, laps,
     steps, lap_start, lap_time, finished, alive, radars) = state  # fmt: skip
    (next_motion, speed_of, move_x, move_y, clear_plane, clear_flat, radar_planes, radar_flat,
     arc_flat, cp_x, cp_y, cp_r2, cp_arc, geometry) = tables  # fmt: skip
    crashed_out, cp_out, lap_out, progress_out = out
    (half, max_x, max_y, width, swept, lap_length, n_cp, max_laps,
     fpx, fpy, fqx, fqy, x0, x1, y0, y1) = geometry  # fmt: skip
    half_lap = 0.5 * lap_length
    n_laps = 0
    for j in range(running.shape[0]):
        c = running[j]
        m = next_motion[motion[c], actions[j]]
        plane = clear_plane[m]
        start = clear_flat[plane + pixel[c]]
        bx, by = px[c] + half, py[c] + half
        x = px[c] + move_x[m]
        x = max_x if x > max_x else (0.0 if x < 0.0 else x)
        y = py[c] + move_y[m]
        y = max_y if y > max_y else (0.0 if y < 0.0 else y)
        cx, cy = x + half, y + half
        pix = int(cy) * int(width) + int(cx)  # centres are >= 0: int() is floor
        speed = speed_of[m]
        hit = clear_flat[plane + pix] == 0 or (swept > 0 and start <= speed)
        motion[c], px[c], py[c], pixel[c] = m, x, y, pix
        steps[c] = t
        distance[c] += speed
        for r in range(radars.shape[1]):
            radars[c, r] = radar_flat[radar_planes[m, r] + pix]
        a = arc_flat[pix]
        if math.isnan(a):
            a = arc[c]
        delta = (a - arc[c] + half_lap) % lap_length - half_lap
        arc[c] = a
        progress[c] += delta
        lap_progress[c] += delta
        progress_out[j] = delta
        crashed_out[j] = hit
        cp_out[j] = False
        lap_out[j] = False
        if hit:
            alive[c] = False
            continue
        k = next_cp[c]
        if k < n_cp and lap_progress[c] >= cp_arc[k]:
            dx, dy = cx - cp_x[k], cy - cp_y[k]
            if dx * dx + dy * dy <= cp_r2[k]:
                next_cp[c] = k = k + 1
                checkpoints[c] += 1
                cp_out[j] = True
        if k == n_cp and x0 <= cx <= x1 and y0 <= cy <= y1:
            if _crosses_forwards(bx, by, cx, cy, fpx, fpy, fqx, fqy):
                laps[c] += 1
                next_cp[c] = 0
                lap_progress[c] -= lap_length
                lap_time[c] = steps[c] - lap_start[c]
                lap_start[c] = steps[c]
                if max_laps > 0 and laps[c] >= max_laps:
                    finished[c] = True
                lap_out[j] = True
                n_laps += 1
    return n_laps
