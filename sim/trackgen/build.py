"""Build a track from its spec: centre line, layout, image, measured aspects, JSON document.

How a track is built from a ``TrackSpec`` (``sim.trackgen.spec``; geometry in
``sim.trackgen.geometry``):

1. ``control_polygon``: the spec's points, or a random star-shaped polygon from a seeded
   ``numpy.random.Generator``, turned so its start edge points east or west and stretched
   until the rounded track fills the image.
2. ``corner_radii`` and ``centre_line``: each corner becomes a circular arc tangent to both
   edges (straights and arcs, as circuits are laid out), sampled every ``CENTRE_STEP`` px,
   starting at the finish point on the start edge.
3. ``check_clearance``: parts of the centre line far apart along it must stay
   ``width + 2 * wall_thickness + margin`` apart in space, or a ``TrackSpecError`` says which
   parameter to change.
4. ``layout``: the finish line across the road, the start pose 40 px after it, and
   ``n_checkpoints`` checkpoints evenly spaced by arc length, the last one before the finish.
5. ``sim.trackgen.draw.draw_track`` paints the image; ``sim.trackgen.measure`` measures the
   five aspects from the centre line and the painted walls; ``write_track`` saves both files.

Implements: the study, "Maps" (tracks varied by total distance, straight sections, turn
sections, turn sharpness and track width) and "Simulator" (image tracks with a start and
checkpoints).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim.fileio import atomic_write_text
from sim.trackgen.draw import (
    WALL,
    draw_preview,
    draw_track,
    save_png_atomic,
    wall_mask,
)
from sim.trackgen.geometry import (
    CENTRE_STEP,
    START_OFFSET,
    centre_line,
    check_clearance,
    control_polygon,
    corner_radii,
    start_heading,
)
from sim.trackgen.measure import centreline_aspects, measure_width
from sim.trackgen.spec import TrackSpec
from sim.trackgen.width import road_widths

SIDECAR_CENTRE_STEP = 10.0
"""Spacing of the centre line written into the sidecar, px (every 5th generator point)."""
POINTS_PER_LINE = 6
"""Centre-line points per line of the JSON file."""


@dataclass(frozen=True)
class Layout:
    """Where a generated track starts, what it checks and where a lap ends (pixels, degrees)."""

    start: tuple[float, float, int]
    finish_line: tuple[tuple[float, float], tuple[float, float]]
    checkpoints: tuple[tuple[float, float, float], ...]
    checkpoint_marks: tuple[tuple[np.ndarray, np.ndarray], ...]


def _normal_at(centre: np.ndarray, i: int) -> np.ndarray:
    d = centre[(i + 1) % len(centre)] - centre[i - 1]
    return np.array([-d[1], d[0]]) / np.linalg.norm(d)


def layout(centre: np.ndarray, widths: np.ndarray, start_angle: int, spec: TrackSpec) -> Layout:
    """Finish line across the road at centre[0], start pose ``START_OFFSET`` px after it, and
    checkpoints at arc lengths (k - 1/2) L / n for k = 1..n, so the last is before the finish;
    each as wide as the road (``widths``, per centre-line point) where it lies.

    Implements: the study, "Simulator" (checkpoints in driving order, a finish line).
    """
    n = len(centre)
    half = widths[0] / 2
    normal = _normal_at(centre, 0)
    heading = np.array([math.cos(math.radians(start_angle)), -math.sin(math.radians(start_angle))])
    start = centre[0] + heading * START_OFFSET
    checkpoints, marks = [], []
    for k in range(1, spec.n_checkpoints + 1):
        i = int(round((k - 0.5) * n / spec.n_checkpoints)) % n
        x, y = centre[i]
        radius = spec.checkpoint_radius or round(float(widths[i]) / 2, 1)
        checkpoints.append((round(float(x), 1), round(float(y), 1), float(radius)))
        nrm = _normal_at(centre, i) * (widths[i] / 2 - 4)
        marks.append((centre[i] - nrm, centre[i] + nrm))
    ends = (centre[0] - normal * half, centre[0] + normal * half)
    return Layout(
        start=(round(float(start[0]), 1), round(float(start[1]), 1), int(start_angle) % 360),
        finish_line=(
            (round(float(ends[0][0]), 1), round(float(ends[0][1]), 1)),
            (round(float(ends[1][0]), 1), round(float(ends[1][1]), 1)),
        ),
        checkpoints=tuple(checkpoints),
        checkpoint_marks=tuple(marks),
    )


@dataclass(frozen=True)
class Plan:
    """A track's geometry before any pixel is painted: control polygon, corner radii, start
    edge and heading, centre line and the road width at each centre-line point."""

    points: np.ndarray
    radii: np.ndarray
    start_edge: int
    angle: int
    centre: np.ndarray
    widths: np.ndarray


def plan_track(spec: TrackSpec) -> Plan:
    """The geometry of ``spec`` (steps 1-3 of the module docstring), checked: cheap, so that a
    family of random specs can try draws until one fits.

    Raises:
        TrackSpecError: naming the parameter to change when the track would not fit, overlap
            itself, taper too fast or have corners tighter than the road allows.
    """
    points, start = control_polygon(spec)
    angle = start_heading(points, start)
    radii = corner_radii(points, start, spec)
    centre = centre_line(points, radii, start)
    widths = road_widths(points, radii, start, spec, len(centre))
    check_clearance(centre, spec, widths)
    return Plan(points, radii, start, angle, centre, widths)


@dataclass(frozen=True)
class GeneratedTrack:
    """A generated track in memory: its spec, centre line, image and JSON document."""

    spec: TrackSpec
    centre: np.ndarray
    surface: Any
    document: dict[str, Any]

    @property
    def aspects(self) -> dict[str, Any]:
        return self.document["aspects"]


def generate_track(spec: TrackSpec) -> GeneratedTrack:
    """Build a track from its spec: same spec (and seed), same track, bit for bit.

    Raises:
        TrackSpecError: naming the parameter to change when the track would not fit, overlap
            itself or have corners tighter than the road allows.

    Implements: the study, "Maps" (tracks with chosen aspects) and "Simulator" (image tracks).
    """
    geometry = plan_track(spec)
    centre, angle = geometry.centre, geometry.angle
    plan = layout(centre, geometry.widths, angle, spec)
    heading = np.array([math.cos(math.radians(angle)), -math.sin(math.radians(angle))])
    surface = draw_track(
        centre,
        geometry.widths,
        spec.wall_thickness,
        spec.image_size,
        centre[0],
        heading,
        plan.checkpoint_marks,
    )
    aspects = centreline_aspects(centre)
    aspects["track_width"] = round(measure_width(wall_mask(surface), centre), 1)
    document = {
        "name": spec.name,
        "description": spec.description,
        "image": f"{spec.name}.png",
        "start": {"x": plan.start[0], "y": plan.start[1], "angle": plan.start[2]},
        "checkpoints": [{"x": x, "y": y, "radius": r} for x, y, r in plan.checkpoints],
        "finish_line": [list(p) for p in plan.finish_line],
        "wall_color": list(WALL),
        "aspects": aspects,
        "centre_line": sidecar_centre_line(centre),
        "generator": {"module": "sim.trackgen", "spec": spec.to_dict()},
    }
    return GeneratedTrack(spec, centre, surface, document)


def sidecar_centre_line(centre: np.ndarray) -> list[list[float]]:
    """The generator's centre line for the sidecar: every ``SIDECAR_CENTRE_STEP`` px (a subset
    of its own points, so the finish point comes first), in driving order, rounded to 0.1 px.

    ``sim.centreline`` reads it back as the line along which progress is measured.
    """
    every = max(1, int(round(SIDECAR_CENTRE_STEP / CENTRE_STEP)))
    return [[round(float(x), 1), round(float(y), 1)] for x, y in centre[::every]]


def write_track(track: GeneratedTrack, out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``<name>.png`` and ``<name>.json`` into ``out_dir`` (atomically); return both."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    png = save_png_atomic(track.surface, out / track.document["image"])
    return png, atomic_write_text(out / f"{track.spec.name}.json", format_document(track.document))


def format_document(document: dict[str, Any]) -> str:
    """A track's JSON, one field per line (one checkpoint, spec field or ``POINTS_PER_LINE``
    centre-line points per line inside)."""

    def block(items: list[str], indent: str) -> str:
        return "\n" + ",\n".join(indent + item for item in items) + "\n" + indent[:-2]

    lines = []
    for key, value in document.items():
        if key == "checkpoints":
            text = "[" + block([json.dumps(cp) for cp in value], "    ") + "]"
        elif key == "centre_line":
            rows = [value[i : i + POINTS_PER_LINE] for i in range(0, len(value), POINTS_PER_LINE)]
            items = [", ".join(json.dumps(p) for p in row) for row in rows]
            text = "[" + block(items, "    ") + "]"
        elif key == "generator":
            spec = block([f'"{k}": {json.dumps(v)}' for k, v in value["spec"].items()], "      ")
            rest = "".join(
                f", {json.dumps(k)}: {json.dumps(v)}"
                for k, v in value.items()
                if k not in ("module", "spec")
            )  # e.g. a family's record (``sim.trackgen.aspects``), after the spec
            text = f'{{"module": {json.dumps(value["module"])}, "spec": {{{spec}}}{rest}}}'
        else:
            text = json.dumps(value)
        lines.append(f"  {json.dumps(key)}: {text}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def write_preview(
    tracks: list[GeneratedTrack],
    path: str | Path,
    columns: int = 3,
    thumb: tuple[int, int] = (480, 270),
) -> Path:
    """One image of all tracks: a grid of thumbnails with names and aspects."""
    entries = [(t.spec.name, t.surface, t.aspects) for t in tracks]
    return save_png_atomic(draw_preview(entries, columns, thumb), path)
