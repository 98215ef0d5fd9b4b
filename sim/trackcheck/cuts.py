"""Can a checkpoint or the finish line be driven around? The cut test of ``check_track``.

A car's centre never comes closer than ``centre_clearance`` (10 px for the 40 px car, driving
along a wall) to a wall, so the test runs on the road *eroded* by a little less than that
(``drivable``): slivers of road a centre cannot use do not count as a way around, and the
rasterised edge of a checkpoint circle that just reaches the wall does not leak. The cut's
pixels (the checkpoint's disc; the finish line drawn 3 px thick, so that no diagonal step leaks
through it) are removed, and so is a *far cut*, the road's narrowest cross-section
``BEHIND_PX`` behind the cut along the centre line, which opens the loop (without it the road
is a ring, and the two sides of any single cut stay joined the long way round, however small
the track). The cut is bypassable when the centre-line points just before and just after it
are still in one 8-connected region of what remains, within a box around that stretch of
centre line grown by ``WINDOW_MARGIN`` px (the box only keeps the labelling cheap; the far cut
is what makes the test sound on a track that fits in it).

Implements: issue 8, "every checkpoint and the finish line cut the road from wall to wall, so
they cannot be driven around (a flood fill of the road with the line removed)".
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from sim.car import CORNER_ANGLES, CarParams
from sim.errors import TrackProblem
from sim.track import Track

RASTER_SLACK = 2
"""Pixels of erosion short of the centre clearance: rasterised edges are not exact."""
CUT_THICKNESS = 1.5
"""Half-thickness in px of a line cut (the finish line, the far cut): 3 px, no diagonal leak."""
BEHIND_PX = 800.0
"""The far cut lies this far behind a cut along the centre line (or half a lap if shorter)."""
WINDOW_MARGIN = 300
"""The flood fill runs in the box around that stretch of centre line and the cut, grown by
this many px; a detour leaving it is not looked for."""


def nearest_index(line: np.ndarray, point: tuple[float, float]) -> int:
    """Index of the centre-line sample nearest to ``point``."""
    return int(np.argmin(np.hypot(line[:, 0] - point[0], line[:, 1] - point[1])))


def centre_clearance(params: CarParams) -> float:
    """How close a car's centre can come to a straight wall: the least, over all headings
    relative to the wall, of the largest sideways reach of a footprint corner (10 px for the
    40 px car, driving along the wall: 20 px * sin 30 degrees)."""
    reach = [max(abs(math.sin(math.radians(h + c))) for c in CORNER_ANGLES) for h in range(0, 180)]
    return params.corner_radius * min(reach)


def drivable(wall: np.ndarray, clearance: float) -> np.ndarray:
    """Road pixels at least ~``clearance`` px from every wall pixel and the map's edge.

    The walls are grown by ``clearance`` steps alternating 4- and 8-neighbour dilation (an
    octagon, within 8 % of a disc).
    """
    grown = np.ones((wall.shape[0] + 2, wall.shape[1] + 2), dtype=bool)
    grown[1:-1, 1:-1] = wall
    for step in range(max(0, int(clearance))):
        out = grown.copy()
        out[1:] |= grown[:-1]
        out[:-1] |= grown[1:]
        out[:, 1:] |= grown[:, :-1]
        out[:, :-1] |= grown[:, 1:]
        if step % 2 == 0:
            out[1:, 1:] |= grown[:-1, :-1]
            out[1:, :-1] |= grown[:-1, 1:]
            out[:-1, 1:] |= grown[1:, :-1]
            out[:-1, :-1] |= grown[1:, 1:]
        grown = out
    return ~grown[1:-1, 1:-1]


class Cut:
    """Pixels a car's centre must pass through: a boolean patch ``mask`` whose top-left pixel
    is ``(x0, y0)``, around the point ``centre`` where the centre line meets it."""

    def __init__(self, x0: int, y0: int, mask: np.ndarray, centre: tuple[float, float]) -> None:
        self.x0, self.y0, self.mask, self.centre = x0, y0, mask, centre

    def contains(self, x: int, y: int) -> bool:
        h, w = self.mask.shape
        inside = 0 <= x - self.x0 < w and 0 <= y - self.y0 < h
        return inside and bool(self.mask[y - self.y0, x - self.x0])

    @classmethod
    def disc(cls, cx: float, cy: float, radius: float) -> Cut:
        """Pixels whose centre lies within ``radius`` of (cx, cy)."""
        x0, y0 = math.floor(cx - radius) - 1, math.floor(cy - radius) - 1
        size = int(math.ceil(2 * radius)) + 3
        ys, xs = np.mgrid[y0 : y0 + size, x0 : x0 + size] + 0.5
        return cls(x0, y0, (xs - cx) ** 2 + (ys - cy) ** 2 <= radius * radius, (cx, cy))

    @classmethod
    def segment(cls, a: tuple[float, float], b: tuple[float, float], half: float) -> Cut:
        """Pixels whose centre lies within ``half`` of the segment a-b."""
        (ax, ay), (bx, by) = a, b
        x0, y0 = math.floor(min(ax, bx) - half) - 1, math.floor(min(ay, by) - half) - 1
        x1, y1 = math.ceil(max(ax, bx) + half) + 2, math.ceil(max(ay, by) + half) + 2
        ys, xs = np.mgrid[y0:y1, x0:x1] + 0.5
        dx, dy = bx - ax, by - ay
        t = np.clip(((xs - ax) * dx + (ys - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        near = np.hypot(xs - ax - t * dx, ys - ay - t * dy) <= half
        return cls(x0, y0, near, ((ax + bx) / 2, (ay + by) / 2))


def cuts_of(track: Track) -> list[tuple[str, Cut]]:
    """Each checkpoint's disc and the finish line, named as the sidecar names them."""
    cuts = [
        (f"checkpoints[{i}]", Cut.disc(c.x, c.y, c.radius)) for i, c in enumerate(track.checkpoints)
    ]
    a, b = track.finish_line
    return cuts + [("finish_line", Cut.segment(a, b, CUT_THICKNESS))]


def pixel_mask(array: np.ndarray):
    """A ``pygame.mask.Mask`` set where the boolean (height, width) ``array`` is True."""
    import pygame

    surface = pygame.Surface(array.shape[::-1], 0, 8)
    pygame.surfarray.pixels2d(surface)[:] = array.T
    surface.set_colorkey(0)
    return pygame.mask.from_surface(surface)


def mask_array(mask) -> np.ndarray:
    """The boolean (height, width) array of a ``pygame.mask.Mask``."""
    import pygame

    surface = mask.to_surface(setcolor=(255, 255, 255, 255), unsetcolor=(0, 0, 0, 255))
    return np.ascontiguousarray(pygame.surfarray.pixels_red(surface).T > 0)


def joined(
    road, a: tuple[int, int], b: tuple[int, int], cuts: Iterable[Cut], box: tuple[int, ...]
) -> bool:
    """Are pixels ``a`` and ``b`` in one 8-connected region of the ``road`` Mask inside ``box``
    (x0, y0, x1, y1) once the cuts' pixels are removed? (pygame's labelling, in C; its cost
    grows with the box, hence the box)"""
    import pygame

    x0, y0, x1, y1 = box
    rest = pygame.mask.Mask((x1 - x0, y1 - y0))
    rest.draw(road, (-x0, -y0))
    for cut in cuts:
        rest.erase(pixel_mask(cut.mask), (cut.x0 - x0, cut.y0 - y0))
    return bool(rest.connected_component((a[0] - x0, a[1] - y0)).get_at((b[0] - x0, b[1] - y0)))


def around(line: np.ndarray, first: int, last: int, cut: Cut, shape: tuple[int, int]) -> tuple:
    """The box (x0, y0, x1, y1) around samples ``first..last`` (cyclic) and ``cut``, grown by
    ``WINDOW_MARGIN`` and clipped to the map of ``shape`` (height, width)."""
    idx = np.arange(first, last + 1 if last >= first else last + 1 + len(line)) % len(line)
    pts = line[idx]
    h, w = shape
    ch, cw = cut.mask.shape
    x0 = min(pts[:, 0].min(), cut.x0) - WINDOW_MARGIN
    y0 = min(pts[:, 1].min(), cut.y0) - WINDOW_MARGIN
    x1 = max(pts[:, 0].max(), cut.x0 + cw) + WINDOW_MARGIN
    y1 = max(pts[:, 1].max(), cut.y0 + ch) + WINDOW_MARGIN
    return (max(0, int(x0)), max(0, int(y0)), min(w, int(x1) + 1), min(h, int(y1) + 1))


def open_sample(
    line: np.ndarray, i: int, direction: int, road: np.ndarray, cut: Cut
) -> tuple[int, int] | None:
    """The first centre-line sample from index ``i`` in ``direction`` (+1 ahead, -1 behind)
    whose pixel is drivable and outside ``cut``; None within a quarter lap."""
    h, w = road.shape
    for j in range(1, len(line) // 4):
        x, y = (math.floor(v) for v in line[(i + direction * j) % len(line)])
        if 0 <= x < w and 0 <= y < h and road[y, x] and not cut.contains(x, y):
            return (x, y)
    return None


def cross_section(road: np.ndarray, p: np.ndarray, directions: int = 36) -> np.ndarray:
    """The narrowest chord of drivable road through ``p``: its two ends (2, 2), each the last
    road step before a wall. In a stretch of road this runs across it, from wall to wall, even
    where a coarse centre line (one derived from the checkpoints) does not follow the road.

    Of equally narrow chords, the first direction's (from east, turning toward +y) is kept.
    """
    units = [
        np.array([math.cos(angle), math.sin(angle)])
        for angle in np.arange(directions) * math.pi / directions
    ]
    rays = np.array(units + [-u for u in units])  # each direction ahead, then back
    extent = road_extents(road, p, rays)
    ahead, back = extent[:directions], extent[directions:]
    best = int(np.argmin(ahead + back))
    u = units[best]
    return np.array([p + int(ahead[best]) * u, p - int(back[best]) * u])


def road_extents(road: np.ndarray, p: np.ndarray, rays: np.ndarray, chunk: int = 64) -> np.ndarray:
    """For each unit vector of ``rays`` (n, 2): how many 1 px steps from ``p`` along it stay on
    drivable road (at most the map's diagonal). All rays at once, ``chunk`` steps at a time:
    a chord across a road ends within the first chunk or two."""
    h, w = road.shape
    steps = int(math.hypot(h, w)) - 1
    extent = np.full(len(rays), max(steps, 0))
    todo = np.arange(len(rays))
    for first in range(1, steps + 1, chunk):
        t = np.arange(first, min(first + chunk, steps + 1))
        xs = np.floor(p[0] + t * rays[todo, 0][:, None]).astype(int)
        ys = np.floor(p[1] + t * rays[todo, 1][:, None]).astype(int)
        inside = (xs >= 0) & (ys >= 0) & (xs < w) & (ys < h)
        ok = inside & road[np.clip(ys, 0, h - 1), np.clip(xs, 0, w - 1)]
        ended = ~ok.all(axis=1)
        extent[todo[ended]] = first - 1 + np.argmin(ok[ended], axis=1)
        todo = todo[~ended]
        if not todo.size:
            break
    return extent


def far_cut(line: np.ndarray, i: int, road: np.ndarray) -> Cut | None:
    """The road's cross-section, grown 2 px past its ends into the walls, at the first drivable
    sample from index ``i`` backwards (within an eighth of a lap): it opens the loop behind a
    cut, so that the cut's two sides are not joined the long way round."""
    h, w = road.shape
    for j in range(len(line) // 8):
        k = (i - j) % len(line)
        x, y = (math.floor(v) for v in line[k])
        if 0 <= x < w and 0 <= y < h and road[y, x]:
            a, b = cross_section(road, line[k])
            u = (a - b) / max(float(np.hypot(*(a - b))), 1e-9)
            return Cut.segment(tuple(a + 2 * u), tuple(b - 2 * u), CUT_THICKNESS)
    return None


def bypass_problem(
    track: Track,
    road: np.ndarray,
    road_mask,
    line: np.ndarray,
    where: str,
    cut: Cut,
    margin: float,
) -> TrackProblem | None:
    """Can a car's centre get from just before ``cut`` to just after it along the road without
    touching it? Then say where it can pass (see the module docstring for the test).

    Implements: issue 8, "every checkpoint and the finish line cut the road from wall to wall".
    """
    i = nearest_index(line, cut.centre)
    before, after = open_sample(line, i, -1, road, cut), open_sample(line, i, +1, road, cut)
    if before is None or after is None:
        return TrackProblem(
            where, "covers the centre line for a quarter lap or more; make it smaller"
        )
    step = float(np.hypot(*(line[1] - line[0])))
    behind = min(len(line) // 2, int(BEHIND_PX / step))
    far = far_cut(line, (i - behind) % len(line), road)
    if far is None:
        return None
    ahead = min(len(line) // 4, int(WINDOW_MARGIN / step))
    box = around(line, (i - behind) % len(line), (i + ahead) % len(line), cut, road.shape)
    if not joined(road_mask, before, after, [cut, far], box):
        return None
    if where == "finish_line":
        return TrackProblem(where, finish_bypass_message(track, margin))
    k = int(where[len("checkpoints[") : -1])
    return TrackProblem(where, checkpoint_bypass_message(track.checkpoints[k], k, road, line, i))


def checkpoint_bypass_message(cp, k: int, road: np.ndarray, line: np.ndarray, i: int) -> str:
    """How much drivable road the checkpoint's circle leaves open, across the road at the
    centre-line sample ``i`` nearest its centre, and the radius that would close it."""
    ends = cross_section(road, line[i])
    centre = np.array([cp.x, cp.y])
    length = int(round(float(np.hypot(*(ends[1] - ends[0])))))
    points = ends[0] + np.linspace(0.0, 1.0, length + 1)[:, None] * (ends[1] - ends[0])
    gap = int(np.sum(np.hypot(*(points - centre).T) > cp.radius))
    need = math.ceil(max(float(np.hypot(*(e - centre))) for e in ends)) + 1
    how = (
        f"a car can drive around it ({gap} px of the road's {length} px cross-section lie"
        " outside the circle)"
        if gap
        else "the road just before and just after it stays connected around it"
    )
    return (
        f"checkpoint {k} at ({cp.x}, {cp.y}), radius {cp.radius}, does not cut the road from"
        f" wall to wall: {how}; give it a radius of at least {need} or move its centre to the"
        " middle of the road"
    )


def finish_bypass_message(track: Track, margin: float, search: int = 300) -> str:
    """Name an end of the finish line that lies in open road (farther than ``margin`` from any
    wall), and how far the wall is."""
    for k, (x, y) in enumerate(track.finish_line):
        distance = nearest_wall(track.wall, x, y, search)
        if distance > margin:
            far = f"{distance:.0f} px" if distance < search else f"more than {search} px"
            return (
                f"a car can drive around it: its end finish_line[{k}] ({x}, {y}) lies in open"
                f" road, {far} from the nearest wall; draw it across the road from wall to wall"
            )
    return (
        "a car can drive around it: the road just before and just after it stays connected"
        " (is it drawn across the road, from wall to wall?)"
    )


def nearest_wall(wall: np.ndarray, x: float, y: float, search: int) -> float:
    """Distance from (x, y) to the nearest wall pixel's centre or the map's edge (capped at
    ``search``)."""
    h, w = wall.shape
    edge = min(x, y, w - x, h - y)
    x0, y0 = max(0, math.floor(x) - search), max(0, math.floor(y) - search)
    patch = wall[y0 : math.floor(y) + search + 1, x0 : math.floor(x) + search + 1]
    ys, xs = np.nonzero(patch)
    if len(xs) == 0:
        return min(max(edge, 0.0), float(search))
    d = np.hypot(xs + x0 + 0.5 - x, ys + y0 + 0.5 - y).min()
    return float(min(d, max(edge, 0.0), search))
