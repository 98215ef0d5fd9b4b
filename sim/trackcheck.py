"""Can a track be lapped as its sidecar says? Every problem of a loaded track, in one list.

``check_track`` looks at a ``Track`` against its image and returns a ``TrackProblem`` per thing
wrong (``sim.load_track`` raises them together in one ``TrackError``; ``python -m sim check``
prints them):

* ``aspects`` values are numbers (section counts whole numbers);
* ``wall_color`` occurs in the image (else every pixel is road, and nothing else is checked);
* the start pose: its centre and the car's four footprint corners on road, and room ahead
  (no corner on a wall for ``ROOM_STEPS`` steps straight ahead at the minimum speed);
* every checkpoint centre on road, and the sidecar's centre line passing the checkpoints in
  their order;
* every checkpoint and the finish line cut the road from wall to wall (``bypass_problem``);
* with ``CarParams.crash_test == "corners"`` only, walls at least as thick as a car corner
  moves in one step at top speed (``thin_wall_problem``): the swept test cannot be tunnelled.

How a cut is tested. A car's centre never comes closer than ``centre_clearance`` (10 px for the
40 px car, driving along a wall) to a wall, so the test runs on the road *eroded* by a little
less than that: slivers of road a centre cannot use do not count as a way around, and the
rasterised edge of a checkpoint circle that just reaches the wall does not leak. The cut's
pixels (the checkpoint's disc; the finish line drawn 3 px thick, so that no diagonal step leaks
through it) are removed, and so is a *far cut*, the road's narrowest cross-section
``BEHIND_PX`` behind the cut along the centre line, which opens the loop (without it the road
is a ring, and the two sides of any single cut stay joined the long way round, however small
the track). The cut is bypassable when the centre-line points just before and just after it
are still in one 8-connected region of what remains, within a box around that stretch of
centre line grown by ``WINDOW_MARGIN`` px (the box only keeps the labelling cheap; the far cut
is what makes the test sound on a track that fits in it).

Implements: issue 8's track checks ("a flood fill of the road with the line removed"; start pose,
wall colour, wall thickness, aspects) on the study's "Simulator" rules.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from sim.car import CORNER_ANGLES, CarParams, Kinematics
from sim.centreline import centre_line
from sim.errors import TrackError, TrackProblem
from sim.footprint import corner_pixel_offsets
from sim.track import ASPECT_KEYS, Track, read_rgb
from sim.trackgen.measure import centreline_aspects, measure_width

ROOM_STEPS = 2
"""Steps at the minimum speed straight ahead that the start pose must leave free."""
RASTER_SLACK = 2
"""Pixels of erosion short of the centre clearance: rasterised edges are not exact."""
CUT_THICKNESS = 1.5
"""Half-thickness in px of a line cut (the finish line, the far cut): 3 px, no diagonal leak."""
BEHIND_PX = 800.0
"""The far cut lies this far behind a cut along the centre line (or half a lap if shorter)."""
WINDOW_MARGIN = 300
"""The flood fill runs in the box around that stretch of centre line and the cut, grown by
this many px; a detour leaving it is not looked for."""
WHOLE_SECTIONS = ("straight_sections", "turn_sections")


def check_track(track: Track, params: CarParams | None = None) -> list[TrackProblem]:
    """Every problem of ``track`` for a car with ``params`` (default ``CarParams()``).

    Implements: issue 8, "load_track reports every problem of a sidecar at once".
    """
    params = params if params is not None else CarParams()
    problems = aspect_problems(track.aspects)
    if not track.wall.any():
        return problems + [wall_colour_problem(track)]
    problems += start_problems(track, params)
    problems += checkpoint_problems(track)
    margin = centre_clearance(params) - RASTER_SLACK
    road = drivable(track.wall, margin)
    road_mask, line = pixel_mask(road), centre_line(track)
    for where, cut in cuts_of(track):
        if where != "finish_line" and track.is_wall(*cut.centre):
            continue  # reported above as a centre on a wall
        problem = bypass_problem(track, road, road_mask, line, where, cut, margin)
        if problem is not None:
            problems.append(problem)
    if params.crash_test == "corners":
        thin = thin_wall_problem(track, params)
        problems += [thin] if thin is not None else []
    return problems


def measured_aspects(track: Track) -> dict[str, float | int]:
    """The five aspects measured from the track's centre line and walls (``sim.trackgen``'s
    definitions; rough when the centre line is derived from the checkpoints)."""
    line = centre_line(track)
    aspects = centreline_aspects(line)
    aspects["track_width"] = round(measure_width(track.wall, line), 1)
    return aspects


def aspect_problems(aspects: dict) -> list[TrackProblem]:
    """Aspect values must be non-negative numbers, the section counts whole numbers."""
    problems = []
    for key in (k for k in ASPECT_KEYS if k in aspects):
        value = aspects[key]
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not math.isfinite(value) or value < 0:
            problems.append(
                TrackProblem(f"aspects.{key}", f"must be a non-negative number, got {value!r}")
            )
        elif key in WHOLE_SECTIONS and value != int(value):
            problems.append(TrackProblem(f"aspects.{key}", f"must be a whole number, got {value}"))
    return problems


def wall_colour_problem(track: Track) -> TrackProblem:
    """``wall_color`` matches no pixel: name the image's most common colours instead."""
    common = ""
    try:
        rgb = read_rgb(track.image_path, track.image_path).reshape(-1, 3).astype(np.int64)
        packed, counts = np.unique(rgb @ [65536, 256, 1], return_counts=True)
        top = np.argsort(counts, kind="stable")[::-1][:3]
        share = [
            f"{[int(packed[i]) >> 16, int(packed[i]) >> 8 & 255, int(packed[i]) & 255]}"
            f" ({100 * counts[i] / len(rgb):.0f} %)"
            for i in top
        ]
        common = f"; its most common colours are {', '.join(share)}"
    except TrackError:
        pass
    return TrackProblem(
        "wall_color",
        f"{list(track.wall_color)} occurs nowhere in {track.image_path.name}, so every pixel is"
        f" road and the checkpoints and finish line cannot be checked{common}; set wall_color"
        " to the walls' colour",
    )


def start_problems(track: Track, params: CarParams) -> list[TrackProblem]:
    """The start centre and the four footprint corners on road, then ``ROOM_STEPS`` free steps
    ahead at the minimum speed (corners as ``sim.footprint`` places them)."""
    s = track.start
    if track.is_wall(s.x, s.y):
        return [TrackProblem("start", f"start pose ({s.x}, {s.y}) is on a wall")]
    if s.angle % params.turn_step:
        step = params.turn_step
        return [TrackProblem("start.angle", f"{s.angle} is not a multiple of the turn step {step}")]
    kin = Kinematics.of(params)
    k = s.angle // params.turn_step
    offsets = corner_pixel_offsets(kin)[k]
    dx, dy = kin.dirs[k]
    for n in range(ROOM_STEPS + 1):
        x, y = s.x + n * params.min_speed * dx, s.y + n * params.min_speed * dy
        hit = [(cx, cy) for cx, cy in corner_pixels(x, y, offsets) if track.is_wall(cx, cy)]
        if hit and n == 0:
            return [
                TrackProblem(
                    "start",
                    f"at the start pose ({s.x}, {s.y}, {s.angle}) a corner of the {params.size} px"
                    f" car is on a wall at {hit[0]}; move the start away from the edge",
                )
            ]
        if hit:
            return [
                TrackProblem(
                    "start",
                    f"no room ahead: {n} step(s) of {params.min_speed} px straight ahead of"
                    f" ({s.x}, {s.y}) at heading {s.angle} put a corner of the car on a wall at"
                    f" {hit[0]}; point the start along the road",
                )
            ]
    return []


def corner_pixels(x: float, y: float, offsets: Iterable[tuple[int, int]]) -> list[tuple[int, int]]:
    """The footprint corners' pixels of a car centred at (x, y) (``sim.footprint``'s rule)."""
    ix, iy = math.floor(x), math.floor(y)
    return [(ix + ox, iy + oy) for ox, oy in offsets]


def checkpoint_problems(track: Track) -> list[TrackProblem]:
    """Checkpoint centres on road; a sidecar centre line must pass them in their order."""
    problems = [
        TrackProblem(f"checkpoints[{i}]", f"checkpoint {i} centre ({cp.x}, {cp.y}) is on a wall")
        for i, cp in enumerate(track.checkpoints)
        if track.is_wall(cp.x, cp.y)
    ]
    if track.centre_line is not None:
        line = centre_line(track)
        order = [nearest_index(line, (cp.x, cp.y)) for cp in track.checkpoints]
        if order != sorted(order):
            problems.append(
                TrackProblem(
                    "centre_line",
                    "does not pass the checkpoints in their order from the finish line (nearest"
                    f" points at {order} of {len(line)}); list its points in driving order",
                )
            )
    return problems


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


def road_extent(road: np.ndarray, p: np.ndarray, direction: np.ndarray) -> int:
    """How many 1 px steps from ``p`` along ``direction`` stay on drivable road."""
    h, w = road.shape
    t = np.arange(1, int(math.hypot(h, w)))
    xs = np.floor(p[0] + t * direction[0]).astype(int)
    ys = np.floor(p[1] + t * direction[1]).astype(int)
    inside = (xs >= 0) & (ys >= 0) & (xs < w) & (ys < h)
    ok = inside & road[np.clip(ys, 0, h - 1), np.clip(xs, 0, w - 1)]
    return int(np.argmin(ok)) if not ok.all() else len(t)


def cross_section(road: np.ndarray, p: np.ndarray, directions: int = 36) -> np.ndarray:
    """The narrowest chord of drivable road through ``p``: its two ends (2, 2), each the last
    road step before a wall. In a stretch of road this runs across it, from wall to wall, even
    where a coarse centre line (one derived from the checkpoints) does not follow the road."""
    best = None
    for angle in np.arange(directions) * math.pi / directions:
        u = np.array([math.cos(angle), math.sin(angle)])
        ahead, back = road_extent(road, p, u), road_extent(road, p, -u)
        if best is None or ahead + back < best[0]:
            best = (ahead + back, p + ahead * u, p - back * u)
    return np.array(best[1:])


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


def corner_step_reach(params: CarParams) -> float:
    """The farthest a footprint corner moves in one step at top speed, turning or not (px)."""
    kin, n = Kinematics.of(params), params.n_headings
    reach = 0.0
    for k in range(n):
        for turn in (-1, 0, 1):
            k2 = (k + turn) % n
            dx, dy = kin.dirs[k2]
            for (ax, ay), (bx, by) in zip(kin.corner_offsets[k], kin.corner_offsets[k2]):
                move = math.hypot(params.max_speed * dx + bx - ax, params.max_speed * dy + by - ay)
                reach = max(reach, move)
    return reach


def wall_normals(wall: np.ndarray, xs: np.ndarray, ys: np.ndarray, half: int = 3) -> np.ndarray:
    """Unit vectors into the wall at pixels (xs, ys): toward the centroid of the wall pixels
    in the (2 half + 1)^2 box around each (off-map counts as wall); zero where it is centred."""
    h, w = wall.shape
    oy, ox = np.mgrid[-half : half + 1, -half : half + 1]
    ox, oy = ox.ravel(), oy.ravel()
    px, py = xs[:, None] + ox[None, :], ys[:, None] + oy[None, :]
    on_map = (px >= 0) & (py >= 0) & (px < w) & (py < h)
    hit = ~on_map | wall[np.clip(py, 0, h - 1), np.clip(px, 0, w - 1)]
    g = np.column_stack([hit @ ox, hit @ oy]).astype(float)
    norm = np.hypot(g[:, 0], g[:, 1])
    return np.where(norm[:, None] > 0, g / np.maximum(norm, 1e-12)[:, None], 0.0)


def wall_thickness(wall: np.ndarray, xs: np.ndarray, ys: np.ndarray, limit: int) -> np.ndarray:
    """Thickness of the wall next to road pixels (xs, ys), along its normal: the wall pixels
    a ray crosses before it reaches non-wall pixels again; ``inf`` beyond ``limit`` px, off the
    map, or where the ray meets no wall within 3 px."""
    h, w = wall.shape
    n = wall_normals(wall, xs, ys)
    t = np.arange(1, limit + 1)
    px = np.floor(xs[:, None] + 0.5 + t[None, :] * n[:, 0:1]).astype(int)
    py = np.floor(ys[:, None] + 0.5 + t[None, :] * n[:, 1:2]).astype(int)
    on_map = (px >= 0) & (py >= 0) & (px < w) & (py < h)
    hit = ~on_map | wall[np.clip(py, 0, h - 1), np.clip(px, 0, w - 1)]
    enter = np.argmax(hit, axis=1)
    after = hit | (t[None, :] <= t[enter][:, None])  # a non-wall step after entering = exit
    exits = ~after.all(axis=1)
    exit_at = np.argmin(after, axis=1)
    usable = hit[np.arange(len(xs)), enter] & (enter < 3) & exits & on_map.all(axis=1)
    return np.where(usable, (exit_at - enter).astype(float), np.inf)


def thin_wall_problem(track: Track, params: CarParams) -> TrackProblem | None:
    """Walls next to the start's road thinner than ``corner_step_reach``: with the study's
    corner test a corner can step over them (the swept test cannot be tunnelled)."""
    reach = corner_step_reach(params)
    open_ = ~track.wall
    s = (math.floor(track.start.x), math.floor(track.start.y))
    on_road = mask_array(pixel_mask(open_).connected_component(s))
    touching = np.zeros_like(open_)
    touching[1:] |= track.wall[:-1]
    touching[:-1] |= track.wall[1:]
    touching[:, 1:] |= track.wall[:, :-1]
    touching[:, :-1] |= track.wall[:, 1:]
    ys, xs = np.nonzero(on_road & touching & open_)
    if len(xs) == 0:
        return None
    thickness = wall_thickness(track.wall, xs, ys, math.ceil(reach) + 2)
    thin = np.flatnonzero(thickness < reach)
    if len(thin) == 0:
        return None
    examples = spaced(xs[thin], ys[thin], thickness[thin], 100.0)[:3]
    near = ", ".join(f"({x}, {y}): {d:.0f} px" for x, y, d in examples)
    return TrackProblem(
        "walls",
        f"{len(thin)} road-side wall pixels are on walls thinner than {reach:.1f} px (how far a"
        f" car corner moves in one step at the top speed {params.max_speed}), e.g. near {near};"
        " with crash_test='corners' a car can jump through them: make walls at least"
        f" {math.ceil(reach)} px thick (32 px is safe) or use CarParams(crash_test='swept')",
    )


def spaced(xs: np.ndarray, ys: np.ndarray, d: np.ndarray, gap: float) -> list[tuple]:
    """Points at least ``gap`` px apart, thinnest first (examples for a message)."""
    chosen: list[tuple] = []
    for k in np.argsort(d, kind="stable"):
        x, y = int(xs[k]), int(ys[k])
        if all(math.hypot(x - cx, y - cy) >= gap for cx, cy, _ in chosen):
            chosen.append((x, y, float(d[k])))
    return chosen
