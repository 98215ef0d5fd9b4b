"""The per-track table builders' inner loops, compiled by numba when it is there.

Building a course's tables (``sim.course``) costs a few seconds per 1920 x 1080 map in numpy,
mostly in three loops that numpy can only run one slice at a time: ``sim.radar.first_hits``
(the first wall on a ray from every pixel, for the 24 radar directions and for the swept
clearance test), ``sim.centreline.arc_length_map`` (the nearest centre-line sample of every
pixel near the line) and ``sim.footprint._shifted_or`` (the car-body masks of the clearance
test). This module is each of them written pixel by pixel, with the same
arithmetic on the same float64 and float32 values, so that the compiled tables equal the
numpy ones bit for bit (tests/sim/test_tables.py holds them to it); the numpy functions stay
the reference and are used when numba is not installed (or ``NEATQ_NUMBA=0``).

Implements: our engineering (faster table builds; the tables are those of ``sim.radar``,
``sim.footprint`` and ``sim.centreline``).
"""

from __future__ import annotations

import numpy as np

from sim.batch_kernel import AVAILABLE, numba

__all__ = ["arc_length_map", "first_hits", "shifted_or", "use_compiled"]


def use_compiled(compiled: bool | None) -> bool:
    """Should a builder run its compiled loop? ``compiled`` None means: when numba is there.

    Raises:
        ImportError: ``compiled`` is True and numba is not installed (or is switched off).
    """
    if compiled and not AVAILABLE:
        raise ImportError("compiled=True needs numba: pip install 'neat-vs-qlearning[fast]'")
    return AVAILABLE if compiled is None else bool(compiled)


def _njit(fn):
    return numba.njit(cache=True, nogil=True)(fn) if numba is not None else fn


@_njit
def first_hits(wall, ox, oy, edge_y, edge_x, starts, out, fill):
    """``sim.radar.first_hits(wall, list(zip(ox, oy)))``, compiled, written into ``out`` (a
    (height, width) integer array): for every pixel ``p`` the first ``L`` with
    ``wall[p + (ox[L], oy[L])]`` (off-map counts as wall), or ``fill`` when there is none.

    The same method, given the edge pixels ``(edge_y[i], edge_x[i])`` of each unit step ``s``
    (``i`` in ``starts[s]:starts[s + 1]``, ``s = (sy + 1) * 3 + sx + 1``, from
    ``sim.radar.entered_walls``): each edge pixel ``q`` of the step ``o(L) - o(L - 1)`` marks
    the pixel ``q - o(L)`` with ``L``, and each pixel keeps its smallest mark (numpy marks
    from the longest ``L`` down, so that its last mark, the smallest, wins).
    """
    h, w = wall.shape
    n = ox.shape[0]
    flat = out.reshape(-1)
    flat[:] = n  # marks are below n: the pixels still at n at the end get fill
    # the lengths L whose step is s, with their offsets o(L), packed for the inner loop
    lengths = np.empty(n, dtype=np.int64)
    dxs = np.empty(n, dtype=np.int64)
    dys = np.empty(n, dtype=np.int64)
    for s in range(9):
        sx, sy = s % 3 - 1, s // 3 - 1
        if sx == 0 and sy == 0:
            continue  # a repeated sample is never a first hit
        count = 0
        for L in range(1, n):
            if ox[L] - ox[L - 1] == sx and oy[L] - oy[L - 1] == sy:
                lengths[count], dxs[count], dys[count] = L, ox[L], oy[L]
                count += 1
        for e in range(starts[s], starts[s + 1]):
            qy, qx = edge_y[e], edge_x[e]
            for i in range(count):
                tx, ty = qx - dxs[i], qy - dys[i]
                if 0 <= tx < w and 0 <= ty < h:
                    j = ty * w + tx
                    if lengths[i] < flat[j]:
                        flat[j] = lengths[i]
    walls = wall.reshape(-1)
    for j in range(h * w):
        if walls[j]:
            flat[j] = 0
        elif flat[j] == n:
            flat[j] = fill


@_njit
def arc_length_map(line, s, width, height, reach):
    """``sim.centreline.arc_length_map``, compiled: ``s[i]`` of the sample ``line[i]`` nearest
    to each pixel's centre within ``reach`` (samples visited in order, a later one winning
    only when strictly nearer than the kept distance, which is stored as float32, as numpy
    stores it); NaN elsewhere. float32."""
    out = np.full((height, width), np.nan, dtype=np.float32)
    best = np.full((height, width), np.inf, dtype=np.float32)
    r = int(np.ceil(reach))
    limit = reach * reach
    for i in range(line.shape[0]):
        px, py = line[i, 0], line[i, 1]
        x0, x1 = max(0, int(px) - r), min(width, int(px) + r + 1)
        y0, y1 = max(0, int(py) - r), min(height, int(py) + r + 1)
        si = np.float32(s[i])
        for y in range(y0, y1):
            dy = (y + 0.5) - py
            dyy = dy * dy
            if dyy > limit:
                continue
            # the row's pixels within reach, and a pixel more each side (the test below is exact)
            half_chord = np.sqrt(limit - dyy)
            lo = max(x0, int(np.floor(px - 0.5 - half_chord)) - 1)
            hi = min(x1, int(np.floor(px - 0.5 + half_chord)) + 2)
            for x in range(lo, hi):
                dx = (x + 0.5) - px
                d2 = dx * dx + dyy
                if d2 < best[y, x] and d2 <= limit:
                    best[y, x] = d2
                    out[y, x] = si
    return out


@_njit
def shifted_or(padded, ox, oy, pad, out):
    """``sim.footprint._shifted_or``, compiled, into ``out`` (a (height, width) uint8 plane):
    ``out[y, x]`` = OR over ``i`` of ``padded[pad + y + oy[i], pad + x + ox[i]]``, where
    ``padded`` is the mask (uint8, 0 or 1) inside a border of ``pad`` ones.

    Row by row: one output row stays in the first-level cache while every offset ORs its
    source row into it (numpy ORs whole planes, one offset at a time, at memory speed).
    """
    h, w = out.shape
    for y in range(h):
        row = out[y]
        row[:] = 0
        for i in range(ox.shape[0]):
            src = padded[pad + y + oy[i], pad + ox[i] : pad + ox[i] + w]
            for x in range(w):
                row[x] |= src[x]
