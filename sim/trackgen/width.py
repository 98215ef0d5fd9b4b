"""The road width along a generated track: constant on each corner's arc, blended on straights.

A spec's ``width`` is one number, or one per corner: the width on that corner's arc. Along the
straight between two corners the width changes linearly from one to the next, so a narrowing
section tapers in rather than stepping (linearly, so that two straight legs converging at the
same rate as their widths keep the wall between them equally thick). The taper must not be
too steep: the road's edge may run at most ``MAX_EDGE_SLOPE`` px sideways per px along the
track. (The wall band stays ``wall_thickness`` thick across a taper: it is painted as discs of
radius ``width / 2 + wall_thickness`` around the same centre points as the road's discs.)

Implements: narrowing sections (issue 8's challenge set), as a width profile along the lap.
"""

from __future__ import annotations

import numpy as np

from sim.trackgen.geometry import traced_polyline
from sim.trackgen.measure import closed_length
from sim.trackgen.spec import TrackSpec, TrackSpecError

MAX_EDGE_SLOPE = 0.5
"""Steepest taper of a road edge: px sideways per px along the centre line."""


def road_widths(
    points: np.ndarray, radii: np.ndarray, start: int, spec: TrackSpec, count: int
) -> np.ndarray:
    """The road width at each of the ``count`` evenly spaced samples of the centre line
    (``geometry.centre_line``'s samples: sample k at arc length k L / count from the finish).

    Raises:
        TrackSpecError: naming 'width' when a taper is steeper than ``MAX_EDGE_SLOPE``.
    """
    if not isinstance(spec.width, tuple):
        return np.full(count, float(spec.width))
    raw, spans = traced_polyline(points, radii, start)
    length = closed_length(raw)
    order = [(start + k) % len(points) for k in range(1, len(points) + 1)]
    s = np.arange(count) * (length / count)
    widths = np.empty(count)
    for pos, corner in enumerate(order):
        after = order[(pos + 1) % len(order)]
        a, b = spans[corner]
        widths[(s >= a) & (s <= b)] = spec.width_of_corner(corner)
        begin, end = b, spans[after][0] + (length if pos == len(order) - 1 else 0.0)
        blend_width(widths, s, begin, end, length, corner, after, spec)
    return widths


def blend_width(
    widths: np.ndarray,
    s: np.ndarray,
    begin: float,
    end: float,
    length: float,
    corner: int,
    after: int,
    spec: TrackSpec,
) -> None:
    """Fill the straight from arc length ``begin`` to ``end`` (which may run past ``length``,
    across the finish) with a linear blend from corner ``corner``'s width to ``after``'s."""
    w0, w1 = spec.width_of_corner(corner), spec.width_of_corner(after)
    span = end - begin
    if span <= 1e-9:
        return
    slope = abs(w1 - w0) / 2 / span  # each edge moves by half the change
    if slope > MAX_EDGE_SLOPE:
        raise TrackSpecError(
            f"field 'width': the road changes from {w0:.0f} px at corner {corner} to {w1:.0f}"
            f" px at corner {after} over {span:.0f} px of straight, a taper of {slope:.2f} px"
            f" per px (at most {MAX_EDGE_SLOPE}); change the width less or lengthen the straight"
        )
    u = ((s - begin) % length) / span
    inside = (u > 0) & (u < 1)
    widths[inside] = w0 + (w1 - w0) * u[inside]
