"""The track's centre line and the arc-length map that turns a position into progress.

Progress is measured along the centre line, as racing games and RL racing setups measure it: a
point's *arc length* ``s`` is the distance along the centre line, from the finish line in driving
order, to the centre-line point nearest to it. A step's signed progress is the change of ``s``
(wrapped around the lap, so crossing the finish line forwards is +, never -L): negative when the
car drives backwards, about zero when it circles in place.

The centre line comes from the track's sidecar (``"centre_line"``, written by
``sim.trackgen``), or, for tracks without one, is derived from the layout: the finish line's
midpoint, then the checkpoint centres in driving order, closed back to the finish.

``arc_length_map`` precomputes ``s`` for every pixel near the centre line, so that progress costs
one table lookup per car-step, like the crash test and the radars.

Implements: signed centre-line progress (our extension; the study counts checkpoints only).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from sim import table_kernels
from sim.track import Track

SAMPLE_STEP = 2.0
"""Spacing of the resampled centre line, px."""

UNMAPPED = np.float32(np.nan)
"""The arc length of a pixel farther than ``reach`` from the centre line (a wall or far off)."""


def centre_line(track: Track) -> np.ndarray:
    """The closed centre line, shape (N, 2), in driving order, starting at the finish line.

    The sidecar's ``centre_line`` if it has one, else the finish line's midpoint followed by
    the checkpoint centres; either way resampled every ``SAMPLE_STEP`` px (the closing segment,
    last point -> first, is implied and not repeated).
    """
    if track.centre_line is not None:
        points = np.asarray(track.centre_line, dtype=float)
    else:
        (x1, y1), (x2, y2) = track.finish_line
        points = np.array(
            [((x1 + x2) / 2, (y1 + y2) / 2)] + [(c.x, c.y) for c in track.checkpoints], dtype=float
        )
    return resample_closed(points, SAMPLE_STEP)


def resample_closed(points: np.ndarray, step: float) -> np.ndarray:
    """Points every ~``step`` px along the closed polyline through ``points`` (first kept)."""
    closed = np.vstack([points, points[:1]])
    seg = np.hypot(*np.diff(closed, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(3, int(round(cum[-1] / step)))
    s = np.linspace(0.0, cum[-1], n, endpoint=False)
    return np.column_stack([np.interp(s, cum, closed[:, 0]), np.interp(s, cum, closed[:, 1])])


def lap_length(line: np.ndarray) -> float:
    """Length of the closed polyline ``line``, px."""
    closed = np.vstack([line, line[:1]])
    return float(np.hypot(*np.diff(closed, axis=0).T).sum())


def arc_lengths(line: np.ndarray) -> np.ndarray:
    """Arc length of each point of the closed polyline ``line`` from its first point."""
    seg = np.hypot(*np.diff(line, axis=0).T)
    return np.concatenate([[0.0], np.cumsum(seg)])


def arc_length_map(
    line: np.ndarray, width: int, height: int, reach: float, compiled: bool | None = None
) -> np.ndarray:
    """``s[y, x]``: the arc length of the centre-line sample nearest to pixel (x, y)'s centre,
    for pixels within ``reach`` px of the line; ``UNMAPPED`` (NaN) elsewhere. float32.

    Each sample paints the pixels of its square neighbourhood that are nearer to it than to any
    sample painted before (a brute-force nearest-sample map, restricted to a band around the
    line, so it costs samples x (2 reach)^2, about a second for a bundled map in numpy).
    ``compiled`` (default: when numba is installed) paints pixel by pixel in one compiled loop
    (``sim.table_kernels.arc_length_map``, equal bit for bit); the numpy loop is the reference.
    """
    s = arc_lengths(line)
    if table_kernels.use_compiled(compiled):
        line = np.ascontiguousarray(line, dtype=np.float64)
        return table_kernels.arc_length_map(line, s, int(width), int(height), float(reach))
    out = np.full((height, width), UNMAPPED, dtype=np.float32)
    best = np.full((height, width), np.inf, dtype=np.float32)
    r = int(math.ceil(reach))
    for (px, py), si in zip(line, s):
        x0, x1 = max(0, int(px) - r), min(width, int(px) + r + 1)
        y0, y1 = max(0, int(py) - r), min(height, int(py) + r + 1)
        if x0 >= x1 or y0 >= y1:
            continue
        xs = np.arange(x0, x1, dtype=np.float32) + 0.5 - px
        ys = np.arange(y0, y1, dtype=np.float32)[:, None] + 0.5 - py
        d2 = xs * xs + ys * ys
        window = best[y0:y1, x0:x1]
        closer = (d2 < window) & (d2 <= reach * reach)
        window[closer] = d2[closer]
        out[y0:y1, x0:x1][closer] = si
    return out


def wrapped_delta(before: float | np.ndarray, after: float | np.ndarray, length: float):
    """Signed change of arc length from ``before`` to ``after`` on a lap of ``length`` px,
    wrapped into [-length/2, length/2): crossing the finish line forwards is a small +."""
    half = 0.5 * length
    return (after - before + half) % length - half


def fill_unmapped(arc: np.ndarray, wall: np.ndarray, max_rounds: int = 2000) -> np.ndarray:
    """Spread arc lengths from mapped pixels into unmapped road pixels (4-neighbour steps
    through road only), so that a wide open area still has a progress value everywhere a car
    can go. Pixels no road path reaches stay ``UNMAPPED``. Modifies and returns ``arc``.

    The rule, in rounds (at most ``max_rounds``): each round makes four passes, taking values
    from the neighbour above, below, left and right in that order; in a pass every unmapped
    road pixel whose neighbour on that side is mapped takes its value, all at once, and later
    passes see the earlier passes' values. Only pixels next to one filled in the last four
    passes can take a value in a pass (any older neighbour was offered to them four passes
    ago, on the same side), so each pass looks at those few pixels, not the whole map.
    """
    h, w = arc.shape
    cols = w + 2
    values = np.full((h + 2, cols), np.nan, dtype=arc.dtype)  # a NaN, non-road border
    values[1:-1, 1:-1] = arc
    values = values.reshape(-1)
    road = np.zeros((h + 2, cols), dtype=bool)
    road[1:-1, 1:-1] = ~wall
    road = road.reshape(-1)
    sides = (-cols, cols, -1, 1)  # above, below, left, right: where a pixel takes from
    recent = deque([np.flatnonzero(~np.isnan(values))], maxlen=4)  # the last 4 passes' fills
    for n in range(4 * max_rounds):
        sources = np.concatenate(recent)
        if sources.size == 0:
            break
        takers = sources - sides[n % 4]
        takes = road[takers] & np.isnan(values[takers])
        takers = takers[takes]
        values[takers] = values[sources[takes]]
        recent.append(takers)
    arc[...] = values.reshape(h + 2, cols)[1:-1, 1:-1]
    return arc
