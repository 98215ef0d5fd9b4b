"""The ``challenge`` track set: random tracks with hairpins, chicanes and narrowing sections.

The bundled six can be driven flat out: the wall follower ``sim.baselines.follow_walls`` laps them
at top speed. A challenge track cannot. Each is drawn from one seed by ``ChallengeFamily.spec``:

1. a random star-shaped control polygon (``TrackSpec(seed=...)``: short, medium or long, by
   the seed modulo 3), its corners rounded with radii from ``corner_radius``, the road
   ``base_width`` wide, a few corners narrowed to ``narrow_width`` (narrowing sections);
2. ``hairpins`` *fingers* pushed into the infield from long edges: the road narrows to
   ``hairpin_width``, runs in, turns 180 degrees around an arc of radius ``w / 2 + 20`` to
   ``w / 2 + 24`` px and comes back, the two legs sharing one wall. The widest line through
   such a turn has a radius of about ``r + w / 2 - 12`` px (the outer wall, less the car's
   reach), under the 77 px the car circles with at top speed (20 px per step, 15 degrees per
   step: 20 / (2 sin 7.5)), so the car must slow down there;
3. ``chicanes`` on other long edges: two corners shifted ``chicane_offset`` px to either side
   ``chicane_length`` px apart, a quick left-right that a straight line cannot pass through.

Draws that cannot be built (the track would overlap itself, a corner would be too tight, a
taper too steep) are redrawn from the same generator, so one seed still gives one track. The
set is split like Procgen's levels: training tracks from ``TRAIN_SEEDS``, held-out test tracks
from the disjoint ``TEST_SEEDS``.

Implements: issue 8, "a harder track set, with held-out tracks" (hairpins tighter than the
top-speed turning circle, chicanes, narrowing sections, long and short tracks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.trackgen.build import plan_track
from sim.trackgen.geometry import (
    START_STRAIGHT,
    TURN_CLEARANCE,
    control_polygon,
    edge_vectors,
    turn_angles,
)
from sim.trackgen.measure import closed_length
from sim.trackgen.spec import TrackSpec, TrackSpecError
from sim.trackgen.width import MAX_EDGE_SLOPE

TRAIN_SEEDS = tuple(range(0, 6))
"""Seeds of the training tracks ``ch_train_00`` .. ``ch_train_05``."""
TEST_SEEDS = tuple(range(1000, 1006))
"""Seeds of the held-out test tracks ``ch_test_00`` .. ``ch_test_05`` (disjoint from training)."""


@dataclass(frozen=True)
class TrackSize:
    """A size class: image, corners of the base polygon and how many of each feature."""

    name: str
    image_size: tuple[int, int]
    n_points: tuple[int, int]
    hairpins: int
    chicanes: int


SIZES = (
    TrackSize("short", (1120, 640), (4, 4), hairpins=1, chicanes=0),
    TrackSize("medium", (1440, 810), (4, 4), hairpins=2, chicanes=1),
    TrackSize("long", (1600, 900), (4, 5), hairpins=3, chicanes=2),
)


@dataclass(frozen=True)
class ChallengeFamily:
    """The ranges (low, high) every challenge track's parameters are drawn from, in px.

    Attributes:
        base_width: road width of the track.
        narrow_width: width of a narrowed corner; ``narrow_share`` of the plain corners are.
        narrow_share: fraction of the base polygon's corners that are narrowed.
        corner_radius: arc radius of the base polygon's corners.
        radial_jitter: the base polygon's radial jitter (see ``TrackSpec``).
        angle_jitter: the base polygon's bearing jitter.
        hairpin_width: road width through a hairpin finger.
        hairpin_slack: a hairpin's arc radius above ``width / 2 + TURN_CLEARANCE``.
        hairpin_length: how far a finger reaches into the infield.
        chicane_offset: how far a chicane shifts the road into the infield, relative to the
            road width (a shift of more than ``width - 24`` cannot be driven straight through).
        chicane_length: length of the shifted stretch.
        chicane_ramp: length along the edge of each shift in and out.
        chicane_radius: arc radius of the chicane corners above ``width / 2 + TURN_CLEARANCE``.
        wall_thickness: the wall band on each side of the road.
        shared_wall: the one wall between a finger's legs and between parts that pass close.
        checkpoint_spacing: about this much lap per checkpoint.
        attempts: draws tried per seed before giving up.
    """

    base_width: tuple[float, float] = (96.0, 124.0)
    narrow_width: tuple[float, float] = (66.0, 80.0)
    narrow_share: float = 0.3
    corner_radius: tuple[float, float] = (80.0, 260.0)
    radial_jitter: tuple[float, float] = (0.05, 0.2)
    angle_jitter: tuple[float, float] = (0.0, 0.3)
    hairpin_width: tuple[float, float] = (50.0, 58.0)
    hairpin_slack: tuple[float, float] = (0.0, 4.0)
    hairpin_length: tuple[float, float] = (220.0, 340.0)
    chicane_offset: tuple[float, float] = (-20.0, -8.0)
    chicane_length: tuple[float, float] = (120.0, 160.0)
    chicane_ramp: tuple[float, float] = (60.0, 90.0)
    chicane_radius: tuple[float, float] = (25.0, 45.0)
    wall_thickness: float = 40.0
    shared_wall: float = 44.0
    checkpoint_spacing: float = 350.0
    attempts: int = 400

    def spec(self, seed: int, name: str) -> TrackSpec:
        """The track of ``seed``: the first draw of ``numpy.random.default_rng(seed)`` that
        can be built.

        Raises:
            TrackSpecError: if no draw of ``attempts`` fits (widen the family's ranges).
        """
        rng = np.random.default_rng(seed)
        size = SIZES[seed % len(SIZES)]
        for _ in range(self.attempts):
            try:
                return self.draw(rng, size, name, seed)
            except TrackSpecError:
                continue
        raise TrackSpecError(f"challenge seed {seed}: no draw of {self.attempts} fits")

    def draw(self, rng: np.random.Generator, size: TrackSize, name: str, seed: int) -> TrackSpec:
        """One draw: base polygon, then hairpins and chicanes on its edges, then checked."""
        base = self.base_polygon(rng, size)
        width = float(rng.uniform(*self.base_width))
        narrow = float(rng.uniform(*self.narrow_width))
        corners = [
            Corner(
                tuple(p),
                float(rng.uniform(*self.corner_radius)),
                narrow if rng.random() < self.narrow_share else width,
            )
            for p in base.points
        ]
        features = ["hairpin"] * size.hairpins + ["chicane"] * size.chicanes
        rng.shuffle(features)
        plan = self.place(features, corners, base.start, width)
        polygon, start, n = [], 0, len(corners)
        for i in range(n):
            polygon.append(corners[i])
            if i == base.start:
                start = len(polygon) - 1
            a, b = np.asarray(corners[i].point), np.asarray(corners[(i + 1) % n].point)
            e = (b - a) / np.linalg.norm(b - a)
            free = self.free_span(corners, i)
            spare = free[1] - free[0] - sum(self.slot(kind, width) for kind in plan[i])
            gaps = rng.dirichlet(np.ones(len(plan[i]) + 1)) * spare
            at = free[0]
            for kind, gap in zip(plan[i], gaps):
                at += gap + self.slot(kind, width) / 2
                make = self.finger if kind == "hairpin" else self.chicane
                polygon += make(rng, a + e * at, e, inward(base.points, a, b), width)
                at += self.slot(kind, width) / 2
        polygon = fit_radii(polygon, start)
        for c in polygon:
            if c.radius < c.width / 2 + TURN_CLEARANCE:
                raise TrackSpecError(f"no room for the corner at {c.point}")
        spec = self.track_spec(polygon, start, size, name, seed, n_checkpoints=2)
        lap = closed_length(plan_track(spec).centre)  # raises TrackSpecError if it cannot be built
        count = max(8, int(round(lap / self.checkpoint_spacing)))
        return self.track_spec(polygon, start, size, name, seed, n_checkpoints=count)

    def slot(self, kind: str, width: float) -> float:
        """Length of base edge a hairpin or chicane takes at most, with its arcs (px)."""
        if kind == "hairpin":  # legs' gap at the base plus the two base arcs (turns < 90 deg)
            base_r = width / 2 + TURN_CLEARANCE + 10
            reach = self.hairpin_length[0]
            tip_gap = self.hairpin_width[0] + self.shared_wall + 4.0
            gap = (width + self.shared_wall + 4 - base_r * tip_gap / reach) / (1 - base_r / reach)
            return gap + 2 * base_r + 10
        radius = width / 2 + TURN_CLEARANCE + self.chicane_radius[1]
        return self.chicane_length[1] + 2 * self.chicane_ramp[1] + 2 * radius * 0.5 + 10

    def free_span(self, corners: list[Corner], i: int, spare: float = 10.0) -> tuple[float, ...]:
        """The stretch of edge i (from its start, px) left once its two corners have their
        smallest arcs (radius ``width / 2 + TURN_CLEARANCE``), less ``spare`` at each end."""
        points = np.array([c.point for c in corners])
        half_turn = np.abs(turn_angles(points)) / 2
        j = (i + 1) % len(corners)
        t0 = (corners[i].width / 2 + TURN_CLEARANCE) * math.tan(half_turn[i])
        t1 = (corners[j].width / 2 + TURN_CLEARANCE) * math.tan(half_turn[j])
        taper = abs(corners[i].width - corners[j].width) / 2 / MAX_EDGE_SLOPE
        t0 += taper
        return (t0 + spare, float(edge_lengths(points)[i]) - t1 - spare)

    def place(
        self, features: list[str], corners: list[Corner], start: int, width: float
    ) -> list[list[str]]:
        """The features on each edge: each in turn on the edge with the most room left (the
        start edge keeps its straight), as many per edge as fit.

        Raises:
            TrackSpecError: when the edges are too short for all of them.
        """
        room = {}
        for i in range(len(corners)):
            if i != start:
                low, high = self.free_span(corners, i)
                room[i] = high - low
        plan: list[list[str]] = [[] for _ in corners]
        for kind in features:
            i = max(room, key=lambda k: room[k])
            if room[i] < self.slot(kind, width):
                raise TrackSpecError(f"no edge has room for a {kind}")
            plan[i].append(kind)
            room[i] -= self.slot(kind, width)
        return plan

    def base_polygon(self, rng: np.random.Generator, size: TrackSize) -> BasePolygon:
        """A random star-shaped polygon filling the image (``TrackSpec(seed=...)``'s)."""
        spec = TrackSpec(
            name="base",
            seed=int(rng.integers(2**31)),
            n_points=int(rng.integers(size.n_points[0], size.n_points[1] + 1)),
            radial_jitter=float(rng.uniform(*self.radial_jitter)),
            angle_jitter=float(rng.uniform(*self.angle_jitter)),
            corner_radius=float(np.mean(self.corner_radius)),
            width=self.base_width[1],
            image_size=size.image_size,
        )
        points, start = control_polygon(spec)
        return BasePolygon(np.round(points, 1), start)

    def finger(self, rng, mid: np.ndarray, e: np.ndarray, n_in: np.ndarray, width) -> list:
        """A hairpin finger centred at ``mid`` on an edge along unit ``e``: four corners, out
        and back along ``n_in``. The legs leave ``width`` wide, one wall apart, and narrow to
        the hairpin's width, where they are one wall apart again."""
        w = float(rng.uniform(*self.hairpin_width))
        r = w / 2 + TURN_CLEARANCE + float(rng.uniform(*self.hairpin_slack))
        reach = float(rng.uniform(*self.hairpin_length))
        base_r = width / 2 + TURN_CLEARANCE + float(rng.uniform(0.0, 10.0))
        tip_gap = max(2 * r, w + self.shared_wall) + 4.0  # a short straight at the tip
        # The legs converge from base_gap to tip_gap while the road narrows from width to w,
        # both linearly along the straight between the arcs; base_gap is chosen so that the gap
        # where the base arc (at most base_r long) ends is still width + shared_wall + 4.
        base_gap = (width + self.shared_wall + 4.0 - base_r * tip_gap / reach) / (
            1 - base_r / reach
        )
        out = n_in * reach
        return [
            Corner(tuple(mid - e * base_gap / 2), base_r, width, fixed=True),
            Corner(tuple(mid - e * tip_gap / 2 + out), r, w, fixed=True),
            Corner(tuple(mid + e * tip_gap / 2 + out), r, w, fixed=True),
            Corner(tuple(mid + e * base_gap / 2), base_r, width, fixed=True),
        ]

    def chicane(self, rng, mid: np.ndarray, e: np.ndarray, n_in: np.ndarray, width) -> list:
        """A chicane centred at ``mid`` on an edge along unit ``e``: the road shifts about its
        own width into the infield (``n_in``) and back, two quick S-bends."""
        shift = n_in * (width + float(rng.uniform(*self.chicane_offset)))
        half = float(rng.uniform(*self.chicane_length)) / 2
        ramp = float(rng.uniform(*self.chicane_ramp))
        least = width / 2 + TURN_CLEARANCE
        radius = [least + float(rng.uniform(*self.chicane_radius)) for _ in range(4)]
        return [
            Corner(tuple(mid - e * (half + ramp)), radius[0], width, fixed=True),
            Corner(tuple(mid - e * half + shift), radius[1], width, fixed=True),
            Corner(tuple(mid + e * half + shift), radius[2], width, fixed=True),
            Corner(tuple(mid + e * (half + ramp)), radius[3], width, fixed=True),
        ]

    def track_spec(
        self, polygon: list, start: int, size: TrackSize, name: str, seed: int, n_checkpoints: int
    ) -> TrackSpec:
        """The ``TrackSpec`` of a finished polygon of ``Corner``s."""
        return TrackSpec(
            name=name,
            description=(
                f"Challenge track (seed {seed}, {size.name}): {size.hairpins} hairpin(s) tighter"
                f" than the top-speed turning circle, {size.chicanes} chicane(s), narrowing"
                " sections."
            ),
            points=tuple((round(c.point[0], 1), round(c.point[1], 1)) for c in polygon),
            corner_radius=tuple(round(c.radius, 1) for c in polygon),
            width=tuple(round(c.width, 1) for c in polygon),
            wall_thickness=self.wall_thickness,
            margin=self.shared_wall - 2 * self.wall_thickness,
            n_checkpoints=n_checkpoints,
            start_edge=start,
            image_size=size.image_size,
        )


@dataclass(frozen=True)
class Corner:
    """One corner of a challenge polygon: where it is, its arc radius and the road width;
    ``fixed`` for a feature's corner, whose radius ``fit_radii`` keeps."""

    point: tuple[float, float]
    radius: float
    width: float
    fixed: bool = False


def fit_radii(polygon: list[Corner], start: int) -> list[Corner]:
    """Shrink the plain corners' radii so that every edge keeps the straight it needs between
    its two arcs: 10 px, the taper between two road widths (``sim.trackgen.width``), and on the
    start edge ``START_STRAIGHT``; features keep their radii (the generator would shrink both
    corners of an edge alike)."""
    points = np.array([c.point for c in polygon])
    tan = np.maximum(np.tan(np.abs(turn_angles(points)) / 2), 1e-9)
    radius = np.array([c.radius for c in polygon])
    n = len(polygon)
    room = edge_lengths(points) - 10.0
    for i in range(n):
        room[i] -= abs(polygon[i].width - polygon[(i + 1) % n].width) / 2 / MAX_EDGE_SLOPE
    room[start] -= START_STRAIGHT
    for i in range(n):  # edge i holds corners i and i + 1
        j, k = i, (i + 1) % n
        over = radius[j] * tan[j] + radius[k] * tan[k] - room[i]
        plain = [c for c in (j, k) if not polygon[c].fixed]
        for c in plain if over > 0 else []:
            radius[c] = max(1.0, radius[c] - over / len(plain) / tan[c])
    return [replace(c, radius=float(r)) for c, r in zip(polygon, radius)]


@dataclass(frozen=True)
class BasePolygon:
    """The random polygon a challenge track starts from, and its start edge."""

    points: np.ndarray
    start: int


def edge_lengths(points: np.ndarray) -> np.ndarray:
    """Length of each edge points[i] -> points[i + 1]."""
    return np.linalg.norm(edge_vectors(points), axis=1)


def inward(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The unit normal of edge a -> b pointing toward the polygon's centroid (the infield)."""
    e = (b - a) / np.linalg.norm(b - a)
    normal = np.array([-e[1], e[0]])
    return normal if float((points.mean(axis=0) - (a + b) / 2) @ normal) > 0 else -normal


FAMILY = ChallengeFamily()


def challenge_specs(split: str) -> list[TrackSpec]:
    """The specs of the ``"train"`` or ``"test"`` challenge tracks, in name order."""
    seeds = {"train": TRAIN_SEEDS, "test": TEST_SEEDS}[split]
    return [FAMILY.spec(seed, f"ch_{split}_{k:02d}") for k, seed in enumerate(seeds)]
