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

How a cut is tested: see ``sim.trackcheck.cuts``; thin walls: ``sim.trackcheck.walls``.

Implements: issue 8's track checks ("a flood fill of the road with the line removed"; start pose,
wall colour, wall thickness, aspects) on the study's "Simulator" rules.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from sim.car import CarParams, Kinematics
from sim.centreline import centre_line
from sim.errors import TrackError, TrackProblem
from sim.footprint import corner_pixel_offsets
from sim.track import ASPECT_KEYS, Track, read_rgb
from sim.trackcheck.cuts import (
    RASTER_SLACK,
    bypass_problem,
    centre_clearance,
    cuts_of,
    drivable,
    mask_array,
    nearest_index,
    pixel_mask,
)
from sim.trackcheck.walls import corner_step_reach, thin_wall_problem, wall_thickness
from sim.trackgen.measure import centreline_aspects, measure_width

__all__ = [
    "check_track",
    "corner_step_reach",
    "mask_array",
    "measured_aspects",
    "pixel_mask",
    "start_problems",
    "thin_wall_problem",
    "wall_thickness",
]

ROOM_STEPS = 2
"""Steps at the minimum speed straight ahead that the start pose must leave free."""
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
    k = params.heading_index(s.angle)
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
