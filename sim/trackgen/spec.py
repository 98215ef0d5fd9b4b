"""The parameters of a generated track (``TrackSpec``) and how they are read from JSON.

A spec describes a closed *control polygon* (given explicitly in pixels, or drawn at random
from a seed) whose corners are rounded into circular arcs. Each parameter acts on one of the
study's five map aspects:

* total distance: how far the polygon reaches (``points``, or ``n_points`` spread over the
  image; random polygons are scaled to fill ``image_size``);
* straight sections: what is left of each polygon edge once its corners are rounded
  (``corner_radius`` small against the edges gives long straights);
* turn sections: one turn per corner (``n_points``, ``angle_jitter``, ``radial_jitter``,
  ``wave``);
* turn sharpness: ``corner_radius`` (the largest arc radius, in px) and the corner angles;
* track width: ``width`` (road width in px; one per corner for a road that narrows and widens
  along the lap), with ``wall_thickness`` px of wall on each side.

Implements: the study, "Maps" (tracks varied by their five aspects), as generator parameters.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from sim.errors import TrackError
from sim.fileio import read_json

MIN_WALL_THICKNESS = 32.0
"""Corners move up to ~28 px per step at top speed; thinner walls let cars tunnel through."""


class TrackSpecError(TrackError):
    """A track spec has a missing, unknown or invalid field, or describes an impossible track."""


@dataclass(frozen=True)
class TrackSpec:
    """Parameters of one generated track (lengths in pixels, angles in degrees).

    Attributes:
        name: track name; also the stem of the PNG and JSON files written.
        description: free text copied into the track's JSON.
        points: the control polygon [(x, y), ...] in driving order, in image pixels; None to
            draw one at random from ``seed``.
        seed: seed of the ``numpy.random.Generator`` that draws a random polygon.
        n_points: corners of a random polygon (>= 3).
        radial_jitter: random corner distance from the centre varies by this fraction (0..0.9).
        angle_jitter: random corner bearings vary by this fraction of their even spacing (0..0.9).
        wave: every second random corner sits this fraction closer to the centre (0..0.9):
            corners alternating in and out make the track twist from one bend into the next.
        corner_radius: the largest arc radius a corner is rounded with (one value, or one per
            corner); a corner whose neighbours are too close gets the largest radius that fits.
        width: road width (one value, or one per corner: the width on that corner's arc, blended
            smoothly along the straights between corners).
        wall_thickness: thickness of the white wall band on each side of the road (>= 32).
        margin: extra space required between parts of the track that pass each other; it may
            be negative down to ``32 - 2 * wall_thickness``, where the two parts share one wall
            (of ``2 * wall_thickness + margin`` px) instead of each having its own.
        n_checkpoints: checkpoints per lap, evenly spaced along the centre line.
        checkpoint_radius: checkpoint circle radius; None for half the road width.
        start_edge: index i of the polygon edge points[i] -> points[i+1] on which the start and
            finish lie; None for the longest edge. Its direction must be a multiple of 15
            degrees (random polygons are turned so that it is).
        image_size: (width, height) of the image.
    """

    name: str
    description: str = ""
    points: tuple[tuple[float, float], ...] | None = None
    seed: int | None = None
    n_points: int = 8
    radial_jitter: float = 0.25
    angle_jitter: float = 0.3
    wave: float = 0.0
    corner_radius: float | tuple[float, ...] = 200.0
    width: float | tuple[float, ...] = 140.0
    wall_thickness: float = 40.0
    margin: float = 40.0
    n_checkpoints: int = 10
    checkpoint_radius: float | None = None
    start_edge: int | None = None
    image_size: tuple[int, int] = (1920, 1080)

    def __post_init__(self) -> None:
        for key in ("points", "corner_radius", "width", "image_size"):  # JSON-style lists
            object.__setattr__(self, key, _as_tuple(getattr(self, key)))
        validate_spec(self)

    @property
    def n_corners(self) -> int:
        return len(self.points) if self.points is not None else self.n_points

    def radius_of_corner(self, i: int) -> float:
        """The requested (largest) arc radius at corner i."""
        if isinstance(self.corner_radius, tuple):
            return float(self.corner_radius[i])
        return float(self.corner_radius)

    def width_of_corner(self, i: int) -> float:
        """The road width on corner i's arc."""
        return float(self.width[i]) if isinstance(self.width, tuple) else float(self.width)

    @property
    def max_width(self) -> float:
        """The widest the road gets."""
        return float(max(self.width)) if isinstance(self.width, tuple) else float(self.width)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict that ``spec_from_dict`` turns back into an equal spec."""
        data = asdict(self)
        for key in ("points", "corner_radius", "width", "image_size"):
            if isinstance(data[key], tuple):
                data[key] = [list(v) if isinstance(v, tuple) else v for v in data[key]]
        return data


def _fail(key: str, problem: str) -> TrackSpecError:
    return TrackSpecError(f"field {key!r} {problem}")


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _check_number(spec: TrackSpec, key: str, low: float, high: float = math.inf) -> None:
    value = getattr(spec, key)
    if not _is_number(value) or not low <= value <= high:
        raise _fail(key, f"must be a number in [{low}, {high}], got {value!r}")


def validate_spec(spec: TrackSpec) -> None:
    """Raise ``TrackSpecError`` naming the first field that has a wrong type or value."""
    if not isinstance(spec.name, str) or not spec.name or "/" in spec.name:
        raise _fail("name", f"must be a non-empty file stem, got {spec.name!r}")
    if not isinstance(spec.description, str):
        raise _fail("description", f"must be a string, got {spec.description!r}")
    if spec.points is not None:
        ok = isinstance(spec.points, tuple) and len(spec.points) >= 3
        ok = ok and all(len(p) == 2 and all(_is_number(c) for c in p) for p in spec.points)
        if not ok:
            raise _fail("points", f"must be >= 3 points [x, y] in pixels, got {spec.points!r}")
    elif not _is_int(spec.seed):
        raise _fail("seed", f"must be an integer when 'points' is not given, got {spec.seed!r}")
    if not _is_int(spec.n_points) or spec.n_points < 3:
        raise _fail("n_points", f"must be an integer >= 3, got {spec.n_points!r}")
    _check_number(spec, "radial_jitter", 0.0, 0.9)
    _check_number(spec, "angle_jitter", 0.0, 0.9)
    _check_number(spec, "wave", 0.0, 0.9)
    radii = spec.corner_radius if isinstance(spec.corner_radius, tuple) else (spec.corner_radius,)
    if not all(_is_number(r) and r > 0 for r in radii) or (
        isinstance(spec.corner_radius, tuple) and len(radii) != spec.n_corners
    ):
        raise _fail("corner_radius", f"must be a positive number or one per corner, got {radii}")
    widths = spec.width if isinstance(spec.width, tuple) else (spec.width,)
    if not all(_is_number(w) and w >= 20 for w in widths) or (
        isinstance(spec.width, tuple) and len(widths) != spec.n_corners
    ):
        raise _fail("width", f"must be a number >= 20 or one per corner, got {spec.width!r}")
    _check_number(spec, "wall_thickness", MIN_WALL_THICKNESS)
    if _is_number(spec.wall_thickness):
        _check_number(spec, "margin", MIN_WALL_THICKNESS - 2 * spec.wall_thickness)
    if not _is_int(spec.n_checkpoints) or spec.n_checkpoints < 2:
        raise _fail("n_checkpoints", f"must be an integer >= 2, got {spec.n_checkpoints!r}")
    if spec.checkpoint_radius is not None:
        _check_number(spec, "checkpoint_radius", 1.0)
    if spec.start_edge is not None and not (
        _is_int(spec.start_edge) and 0 <= spec.start_edge < spec.n_corners
    ):
        raise _fail("start_edge", f"must be None or 0..{spec.n_corners - 1}, got {spec.start_edge}")
    size = spec.image_size
    if not (isinstance(size, tuple) and len(size) == 2 and all(_is_int(v) and v > 0 for v in size)):
        raise _fail("image_size", f"must be [width, height] in pixels, got {size!r}")


def _as_tuple(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_as_tuple(v) for v in value)
    return value


def spec_from_dict(data: Any, source: str | Path = "<spec>") -> TrackSpec:
    """Build a spec from a JSON object with ``TrackSpec`` field names; errors name ``source``."""
    names = [f.name for f in fields(TrackSpec)]
    if not isinstance(data, dict):
        raise TrackSpecError(f"{source}: a track spec must be a JSON object of {names}")
    unknown = [k for k in data if k not in names]
    if unknown or "name" not in data:
        raise TrackSpecError(
            f"{source}: unknown field(s) {unknown}, or no 'name'; allowed fields: {names}"
        )
    try:
        return TrackSpec(**data)
    except TrackSpecError as exc:
        raise TrackSpecError(f"{source}: {exc}") from exc


def load_spec(path: str | Path) -> TrackSpec:
    """Read a track spec from a JSON file (see ``maps/README.md``, "Your own generated track")."""
    path = Path(path)
    return spec_from_dict(read_json(path, "track spec", TrackSpecError), path)
