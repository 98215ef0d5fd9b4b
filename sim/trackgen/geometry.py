"""Geometry of a generated track: control polygon, rounded corners, centre line, clearance.

A track's centre line is a closed *control polygon* whose corners are replaced by circular
arcs tangent to both edges, the way circuits are laid out from straights and constant-radius
bends. The centre line is a numpy array of points every ``CENTRE_STEP`` px in driving order,
starting at the finish point. Screen coordinates throughout: x right, y down; headings in
degrees counter-clockwise from east (dx = cos, dy = -sin).

Implements: the study, "Maps" (closed tracks with straights and turns of chosen sharpness).
"""

from __future__ import annotations

import math

import numpy as np

from sim.trackgen.measure import resample_closed
from sim.trackgen.spec import TrackSpec, TrackSpecError

CENTRE_STEP = 2.0
START_OFFSET = 40.0
"""The start pose sits this far after the finish line, on the centre line."""
START_STRAIGHT = 160.0
"""Straight length kept on the start edge: 80 px before the finish line, 60 px after the start."""
EDGE_GRASS = 20.0
"""Grass between the outer wall and the image border."""
TURN_CLEARANCE = 20.0
"""The centre line's arcs have radius >= width / 2 + this, so the inner road edge is an arc."""


def random_polygon(spec: TrackSpec, rng: np.random.Generator | None = None) -> np.ndarray:
    """A star-shaped polygon in unit coordinates, corners in screen-counter-clockwise order.

    Corner k sits at bearing 2 pi k / n (jittered by ``angle_jitter`` of the spacing) and
    distance 1 from the origin (jittered by ``radial_jitter``; odd corners times 1 - ``wave``).
    The draws come from ``rng``, by default ``numpy.random.default_rng(spec.seed)``.

    Implements: random closed tracks as star-shaped polygons (each corner a turn).
    """
    rng = rng if rng is not None else np.random.default_rng(spec.seed)
    n = spec.n_points
    spacing = 2 * math.pi / n
    bearing = -math.pi / 2 + spacing * (
        np.arange(n) + spec.angle_jitter * rng.uniform(-0.5, 0.5, n)
    )
    distance = 1.0 + spec.radial_jitter * rng.uniform(-1.0, 1.0, n)
    distance[1::2] *= 1.0 - spec.wave
    return np.column_stack([distance * np.cos(bearing), -distance * np.sin(bearing)])


def heading_degrees(direction: np.ndarray) -> float:
    """Heading of a pixel-space direction: counter-clockwise from east, y pointing down."""
    return math.degrees(math.atan2(-direction[1], direction[0]))


def rotate_screen(points: np.ndarray, degrees: float) -> np.ndarray:
    """Rotate pixel-space points counter-clockwise on screen (y down) about the origin."""
    a = math.radians(degrees)
    x, y = points[:, 0], points[:, 1]
    return np.column_stack([x * math.cos(a) + y * math.sin(a), -x * math.sin(a) + y * math.cos(a)])


def edge_vectors(points: np.ndarray) -> np.ndarray:
    """Edge i runs from points[i] to points[i + 1] (the last back to the first)."""
    return np.roll(points, -1, axis=0) - points


def border(spec: TrackSpec) -> float:
    """Distance the centre line must keep from the image border."""
    return spec.max_width / 2 + spec.wall_thickness + EDGE_GRASS


def fill_image(points: np.ndarray, spec: TrackSpec) -> np.ndarray:
    """Stretch a polygon (x and y separately) so its bounding box fills the image inside
    ``border``; horizontal edges stay horizontal."""
    low, high = points.min(axis=0), points.max(axis=0)
    room = np.asarray(spec.image_size, dtype=float) - 2 * border(spec)
    return (points - low) / (high - low) * room + border(spec)


def control_polygon(spec: TrackSpec) -> tuple[np.ndarray, int]:
    """The control polygon in pixels and the index of its start edge.

    A random polygon is turned so that its start edge (the longest, unless ``start_edge`` says
    otherwise) points east or west, then stretched to fill the image.

    Implements: the start on a straight whose heading is a multiple of the 15-degree turn step.
    """
    points = np.asarray(spec.points, dtype=float) if spec.points else random_polygon(spec)
    lengths = np.linalg.norm(edge_vectors(points), axis=1)
    start = spec.start_edge if spec.start_edge is not None else int(np.argmax(lengths))
    if spec.points:
        return points, start
    angle = heading_degrees(edge_vectors(points)[start])
    points = rotate_screen(points, (0.0 if abs(angle) <= 90 else 180.0) - angle)
    points[(start + 1) % len(points), 1] = points[start, 1]  # exactly horizontal after rounding
    return fit_curve(fill_image(points, spec), start, spec), start


def fit_curve(points: np.ndarray, start: int, spec: TrackSpec, rounds: int = 6) -> np.ndarray:
    """Stretch a polygon until its rounded centre line (not its corners) fills the image.

    Rounding cuts the corners, and the cut grows with the polygon (longer edges leave room for
    larger arcs), so a few rounds of "scale by wanted / actual extent" settle the size; the aim
    is 4 px inside the border so the last round's error stays inside.
    """
    room = np.asarray(spec.image_size, dtype=float) - 2 * border(spec) - 8.0
    for _ in range(rounds):
        curve = centre_line(points, corner_radii(points, start, spec), start)
        low = curve.min(axis=0)
        scale = room / np.ptp(curve, axis=0)
        points = (points - low) * scale + border(spec) + 4.0
    return points


def turn_angles(points: np.ndarray) -> np.ndarray:
    """Signed turning angle (radians) at each corner, from its incoming to its outgoing edge."""
    out = edge_vectors(points)
    inc = np.roll(out, 1, axis=0)
    cross = inc[:, 0] * out[:, 1] - inc[:, 1] * out[:, 0]
    return np.arctan2(cross, np.sum(inc * out, axis=1))


def corner_radii(points: np.ndarray, start: int, spec: TrackSpec) -> np.ndarray:
    """Arc radius at each corner: the spec's ``corner_radius``, reduced where it does not fit.

    Corner i's arc starts ``r_i * tan(|turn_i| / 2)`` before it (its tangent length). Where
    the two tangent lengths on an edge exceed the edge (minus ``START_STRAIGHT`` on the start
    edge), both shrink by the same factor, so the arcs just meet.

    Implements: turn sharpness as arc radius, bounded below so the road's inner edge stays a
    curve (radius >= width / 2 + ``TURN_CLEARANCE``).
    """
    lengths = np.linalg.norm(edge_vectors(points), axis=1)
    if np.any(lengths < 1.0):
        raise TrackSpecError("field 'points': two consecutive points coincide")
    room = lengths.copy()
    room[start] -= START_STRAIGHT
    if room[start] <= 0:
        raise TrackSpecError(
            f"field 'points'/'n_points': the start edge is {lengths[start]:.0f} px long, it needs"
            f" > {START_STRAIGHT:.0f} px of straight; use fewer points or another 'seed'"
        )
    half_turn = np.abs(turn_angles(points)) / 2
    wanted = np.array([spec.radius_of_corner(i) for i in range(len(points))])
    tangent = wanted * np.tan(half_turn)
    on_edge = tangent + np.roll(tangent, -1)  # edge i holds corners i and i + 1
    shrink = np.minimum(1.0, room / np.maximum(on_edge, 1e-12))
    tangent = tangent * np.minimum(shrink, np.roll(shrink, 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        radii = np.where(half_turn > 1e-9, tangent / np.tan(half_turn), wanted)
    least = np.array([spec.width_of_corner(i) for i in range(len(points))]) / 2 + TURN_CLEARANCE
    for i in np.flatnonzero((radii < least) & (half_turn > 1e-9)):
        raise TrackSpecError(
            f"field 'corner_radius': corner {i} at ({points[i][0]:.0f}, {points[i][1]:.0f}) gets"
            f" radius {radii[i]:.0f} px, needs >= {least[i]:.0f} (width / 2 +"
            f" {TURN_CLEARANCE:.0f});"
            " raise 'corner_radius', spread the 'points' (or use fewer 'n_points', less"
            " 'angle_jitter', another 'seed') or reduce 'width'"
        )
    return radii


def arc_points(corner: np.ndarray, inc: np.ndarray, out: np.ndarray, radius: float) -> np.ndarray:
    """Points of the arc of ``radius`` tangent to unit edge directions ``inc`` and ``out``."""
    turn = math.atan2(inc[0] * out[1] - inc[1] * out[0], float(inc @ out))
    tangent = radius * math.tan(abs(turn) / 2)
    a = corner - inc * tangent
    if abs(turn) < 1e-9:
        return a[None, :]
    centre = a + math.copysign(radius, turn) * np.array([-inc[1], inc[0]])
    phi = np.linspace(0.0, turn, max(2, int(math.ceil(radius * abs(turn) / 1.0))))
    r = a - centre
    return centre + np.column_stack(
        [r[0] * np.cos(phi) - r[1] * np.sin(phi), r[0] * np.sin(phi) + r[1] * np.cos(phi)]
    )


def centre_line(points: np.ndarray, radii: np.ndarray, start: int) -> np.ndarray:
    """The closed centre line (N, 2) sampled every ~``CENTRE_STEP`` px in driving order,
    starting at the finish point, ``START_OFFSET / 2`` before the middle of the straight left
    on the start edge.

    Implements: corner rounding by tangent circular arcs (straights and constant-radius bends).
    """
    raw, _ = traced_polyline(points, radii, start)
    return resample_closed(raw, CENTRE_STEP)


def traced_polyline(
    points: np.ndarray, radii: np.ndarray, start: int
) -> tuple[np.ndarray, np.ndarray]:
    """The centre line before resampling (from the finish point, arcs joined by straights) and
    each corner's arc as (first, last) arc length along it, shape (n_corners, 2)."""
    n = len(points)
    edges = edge_vectors(points)
    unit = edges / np.linalg.norm(edges, axis=1, keepdims=True)
    arcs = [arc_points(points[i], unit[i - 1], unit[i], radii[i]) for i in range(n)]
    straight_from, straight_to = arcs[start][-1], arcs[(start + 1) % n][0]
    finish = (straight_from + straight_to) / 2 - unit[start] * START_OFFSET / 2
    pieces = [finish[None, :]] + [arcs[(start + k) % n] for k in range(1, n + 1)]
    raw = np.vstack(pieces)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(raw, axis=0), axis=1))])
    firsts = np.cumsum([0] + [len(piece) for piece in pieces[:-1]])
    spans = np.zeros((n, 2))
    for k, first in enumerate(firsts[1:], start=1):
        spans[(start + k) % n] = along[first], along[first + len(pieces[k]) - 1]
    keep = np.ones(len(raw), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(raw, axis=0), axis=1) > 1e-9
    return raw[keep], spans


def check_clearance(centre: np.ndarray, spec: TrackSpec, widths: np.ndarray | None = None) -> None:
    """Parts of the centre line far apart along it must be far apart in space, and away from the
    image border; otherwise raise ``TrackSpecError`` naming what to change.

    Two parts need ``(w1 + w2) / 2 + 2 * wall_thickness + margin`` between their centre lines,
    for road widths ``w1``, ``w2`` there (``widths``, one per centre-line point; default the
    spec's single width). "Far apart along it" means more than pi / 2 times that, the arc of a
    hairpin whose two legs are just that far apart.

    Implements: a track that neither overlaps nor nearly touches itself, with a wall band of
    ``wall_thickness`` on each side of every road and ``margin`` between them (one shared wall
    when ``margin`` is negative).
    """
    if widths is None:
        widths = np.full(len(centre), spec.max_width)
    every = max(1, int(round(10.0 / CENTRE_STEP)))
    coarse, width = centre[::every], widths[::every]
    n = len(coarse)
    step = float(np.linalg.norm(coarse[1] - coarse[0]))
    idx = np.arange(n)
    along = np.abs(idx[:, None] - idx[None, :])
    along = np.minimum(along, n - along) * step
    needed = (width[:, None] + width[None, :]) / 2 + 2 * spec.wall_thickness + spec.margin
    gap = np.linalg.norm(coarse[:, None, :] - coarse[None, :, :], axis=2)
    short = gap - needed
    short[along <= math.pi / 2 * needed] = np.inf
    i, j = np.unravel_index(int(np.argmin(short)), short.shape)
    if short[i, j] < 0:
        raise TrackSpecError(
            f"track {spec.name!r}: the centre line passes within {gap[i, j]:.0f} px of itself at"
            f" ({coarse[i][0]:.0f}, {coarse[i][1]:.0f}) and ({coarse[j][0]:.0f},"
            f" {coarse[j][1]:.0f}); it needs >= {needed[i, j]:.0f} (width + 2 * wall_thickness"
            " + margin): spread the 'points' (or change 'seed', 'radial_jitter'), or reduce"
            " 'width', 'wall_thickness' or 'margin'"
        )
    low = border(spec) - 1e-6
    high = np.asarray(spec.image_size) - low
    if np.any(centre < low) or np.any(centre > high):
        raise TrackSpecError(
            f"field 'points': the track must keep {low:.0f} px (width / 2 + wall_thickness +"
            f" {EDGE_GRASS:.0f}) from the image border of {spec.image_size}"
        )


def start_heading(points: np.ndarray, start: int) -> int:
    """The start edge's heading, which must be a multiple of 15 degrees."""
    angle = heading_degrees(edge_vectors(points)[start])
    snapped = round(angle / 15) * 15
    if abs(angle - snapped) > 1e-6:
        raise TrackSpecError(
            f"field 'points'/'start_edge': start edge {start} points at {angle:.3f} degrees; the"
            " car turns in 15-degree steps, so it must point at a multiple of 15 (e.g. make it"
            " horizontal)"
        )
    return int(snapped) % 360
