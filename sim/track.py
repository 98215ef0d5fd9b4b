"""Tracks: a PNG image plus a JSON sidecar that says where to start and what to reach.

The study's simulator draws tracks as images; a car crashes when it touches the track's edge
(pixels of the *wall colour*, pure white in the tutorial simulators the study builds on). We keep
that: the image *is* the physics. The JSON sidecar adds what an image cannot say: the start pose,
the checkpoints in driving order, the finish line, and the five aspects the study varies between
maps (total distance, straight sections, turn sections, turn sharpness, track width).

The format is documented for users in ``maps/README.md``.

Implements: the study, "Simulator" (image tracks, crash on the edge) and the map aspects of its
"Maps" description.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sim.errors import TrackError

ASPECT_KEYS = (
    "total_distance",
    "straight_sections",
    "turn_sections",
    "turn_sharpness",
    "track_width",
)
REQUIRED_KEYS = ("name", "image", "start", "checkpoints", "finish_line", "wall_color", "aspects")
OPTIONAL_KEYS = ("description", "generator", "centre_line")


@dataclass(frozen=True)
class Pose:
    """A car's starting centre (pixels, y down) and heading (degrees, counter-clockwise from east,
    a multiple of 15)."""

    x: float
    y: float
    angle: int


@dataclass(frozen=True)
class Checkpoint:
    """A circle the car's centre must enter; checkpoints count only in driving order."""

    x: float
    y: float
    radius: float


@dataclass(frozen=True)
class Track:
    """A loaded track.

    Attributes:
        name: short name (the JSON file's stem for bundled maps).
        image_path: the PNG on disk.
        json_path: the JSON sidecar on disk (None for tracks built in memory).
        wall: boolean array of shape (height, width), True where a pixel has the wall colour.
        start: the start pose.
        checkpoints: checkpoints in driving order.
        finish_line: ((x1, y1), (x2, y2)), the segment that completes a lap.
        wall_color: RGB of wall pixels.
        aspects: the study's five map aspects (see ``ASPECT_KEYS``).
        description: free text.
        centre_line: the road's centre line as ``(x, y)`` points in driving order, starting at
            the finish line (a closed loop: the last point joins the first); None when the
            sidecar has none, and ``sim.centreline`` then derives one from the checkpoints.
    """

    name: str
    image_path: Path
    json_path: Path | None
    wall: np.ndarray = field(repr=False)
    start: Pose
    checkpoints: tuple[Checkpoint, ...]
    finish_line: tuple[tuple[float, float], tuple[float, float]]
    wall_color: tuple[int, int, int]
    aspects: dict[str, Any]
    description: str = ""
    centre_line: tuple[tuple[float, float], ...] | None = field(default=None, repr=False)

    @property
    def width(self) -> int:
        return int(self.wall.shape[1])

    @property
    def height(self) -> int:
        return int(self.wall.shape[0])

    def is_wall(self, x: float, y: float) -> bool:
        """True if pixel (int(x), int(y)) is a wall or lies off the map."""
        ix, iy = math.floor(x), math.floor(y)
        if ix < 0 or iy < 0 or ix >= self.width or iy >= self.height:
            return True
        return bool(self.wall[iy, ix])

    def surface(self):
        """The track image as a pygame Surface (loaded on demand; needs no display)."""
        import pygame

        return pygame.image.load(str(self.image_path))


def maps_dir() -> Path:
    """The folder of bundled maps, wherever the project is installed."""
    import maps

    return Path(maps.MAPS_DIR)


def list_tracks() -> list[str]:
    """Names of the bundled maps, in their documented order (``maps/*.json``, sorted)."""
    return sorted(p.stem for p in maps_dir().glob("*.json"))


def resolve_track_json(name_or_path: str | Path) -> Path:
    """Find a track's JSON: a bundled map's name, or a path to a JSON file."""
    candidate = Path(name_or_path)
    if candidate.suffix.lower() == ".json" or candidate.exists():
        if not candidate.is_file():
            raise TrackError(f"track file {candidate} does not exist")
        return candidate
    bundled = maps_dir() / f"{name_or_path}.json"
    if bundled.is_file():
        return bundled
    raise TrackError(
        f"unknown track {str(name_or_path)!r}; bundled tracks: {', '.join(list_tracks())} "
        "(or pass the path of a track's .json file)"
    )


def load_track(name_or_path: str | Path) -> Track:
    """Load a bundled track by name (see ``list_tracks()``) or any track by its JSON path.

    Raises:
        TrackError: naming the file and what is wrong (missing image, bad JSON, missing,
            unknown or mistyped fields, a start pose or checkpoint on a wall).
    """
    json_path = resolve_track_json(name_or_path)
    try:
        data = json.loads(json_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"{json_path}: cannot read track file: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise TrackError(f"{json_path}: not valid JSON: {exc}") from exc
    spec = parse_track_spec(data, json_path)
    image_path = (json_path.parent / spec["image"]).resolve()
    wall = load_wall_mask(image_path, spec["wall_color"], json_path)
    track = Track(
        name=spec["name"],
        image_path=image_path,
        json_path=json_path,
        wall=wall,
        start=spec["start"],
        checkpoints=spec["checkpoints"],
        finish_line=spec["finish_line"],
        wall_color=spec["wall_color"],
        aspects=spec["aspects"],
        description=spec["description"],
        centre_line=spec["centre_line"],
    )
    check_track_geometry(track)
    return track


def load_wall_mask(image_path: Path, wall_color: tuple[int, int, int], source: Path) -> np.ndarray:
    """Read a PNG and return a boolean (height, width) array, True where pixels are wall."""
    if not image_path.is_file():
        raise TrackError(f"{source}: image {image_path} does not exist")
    import pygame

    try:
        surface = pygame.image.load(str(image_path))
    except pygame.error as exc:
        raise TrackError(f"{source}: cannot read image {image_path}: {exc}") from exc
    rgb = pygame.surfarray.array3d(surface)  # (width, height, 3)
    return np.ascontiguousarray(np.all(rgb == np.asarray(wall_color), axis=2).T)


def _field_error(path: Path, key: str, problem: str) -> TrackError:
    return TrackError(f"{path}: field {key!r} {problem}")


def _number(value: Any, path: Path, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _field_error(path, key, f"must be a finite number, got {value!r}")
    return float(value)


def _point(value: Any, path: Path, key: str) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise _field_error(path, key, f"must be a point [x, y], got {value!r}")
    return (_number(value[0], path, key), _number(value[1], path, key))


def _parse_start(value: Any, path: Path) -> Pose:
    if not isinstance(value, dict) or set(value) != {"x", "y", "angle"}:
        raise _field_error(
            path, "start", f'must be {{"x": .., "y": .., "angle": ..}}, got {value!r}'
        )
    angle = value["angle"]
    if isinstance(angle, bool) or not isinstance(angle, int) or angle % 15 != 0:
        raise _field_error(path, "start.angle", f"must be an integer multiple of 15, got {angle!r}")
    return Pose(
        _number(value["x"], path, "start.x"), _number(value["y"], path, "start.y"), angle % 360
    )


def _parse_checkpoints(value: Any, path: Path) -> tuple[Checkpoint, ...]:
    if not isinstance(value, list) or not value:
        raise _field_error(path, "checkpoints", "must be a non-empty list of {x, y, radius}")
    out = []
    for i, cp in enumerate(value):
        key = f"checkpoints[{i}]"
        if not isinstance(cp, dict) or set(cp) != {"x", "y", "radius"}:
            raise _field_error(path, key, f'must be {{"x": .., "y": .., "radius": ..}}, got {cp!r}')
        radius = _number(cp["radius"], path, key + ".radius")
        if radius <= 0:
            raise _field_error(path, key + ".radius", f"must be positive, got {radius}")
        out.append(Checkpoint(_number(cp["x"], path, key), _number(cp["y"], path, key), radius))
    return tuple(out)


def _parse_wall_color(value: Any, path: Path) -> tuple[int, int, int]:
    ok = isinstance(value, list | tuple) and len(value) == 3
    ok = ok and all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in value)
    if not ok:
        raise _field_error(path, "wall_color", f"must be [r, g, b] with ints 0..255, got {value!r}")
    return (int(value[0]), int(value[1]), int(value[2]))


def _parse_aspects(value: Any, path: Path) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise _field_error(path, "aspects", f"must be an object with keys {ASPECT_KEYS}")
    missing = [k for k in ASPECT_KEYS if k not in value]
    unknown = [k for k in value if k not in ASPECT_KEYS]
    if missing or unknown:
        raise _field_error(
            path, "aspects", f"missing {missing} / unknown {unknown}; expected {ASPECT_KEYS}"
        )
    return dict(value)


def _parse_centre_line(value: Any, path: Path) -> tuple[tuple[float, float], ...] | None:
    if value is None:
        return None
    if not isinstance(value, list) or len(value) < 3:
        raise _field_error(path, "centre_line", "must be a list of at least 3 points [x, y]")
    return tuple(_point(p, path, f"centre_line[{i}]") for i, p in enumerate(value))


def parse_track_spec(data: Any, path: Path) -> dict[str, Any]:
    """Validate a track JSON document and convert it to typed values."""
    if not isinstance(data, dict):
        raise TrackError(f"{path}: a track file must hold a JSON object, got {type(data).__name__}")
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise TrackError(f"{path}: missing field(s) {missing}; required: {list(REQUIRED_KEYS)}")
    unknown = [k for k in data if k not in REQUIRED_KEYS + OPTIONAL_KEYS]
    if unknown:
        raise TrackError(
            f"{path}: unknown field(s) {unknown}; allowed: {list(REQUIRED_KEYS + OPTIONAL_KEYS)}"
        )
    for key in ("name", "image"):
        if not isinstance(data[key], str) or not data[key]:
            raise _field_error(path, key, f"must be a non-empty string, got {data[key]!r}")
    finish = data["finish_line"]
    if not isinstance(finish, list | tuple) or len(finish) != 2:
        raise _field_error(path, "finish_line", f"must be [[x1, y1], [x2, y2]], got {finish!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _field_error(path, "description", "must be a string")
    return {
        "centre_line": _parse_centre_line(data.get("centre_line"), path),
        "name": data["name"],
        "image": data["image"],
        "start": _parse_start(data["start"], path),
        "checkpoints": _parse_checkpoints(data["checkpoints"], path),
        "finish_line": (
            _point(finish[0], path, "finish_line[0]"),
            _point(finish[1], path, "finish_line[1]"),
        ),
        "wall_color": _parse_wall_color(data["wall_color"], path),
        "aspects": _parse_aspects(data["aspects"], path),
        "description": description,
    }


def check_track_geometry(track: Track) -> None:
    """The start pose and every checkpoint centre must lie on the road (not on a wall pixel)."""
    where = track.json_path or track.image_path
    if track.is_wall(track.start.x, track.start.y):
        raise TrackError(f"{where}: start pose ({track.start.x}, {track.start.y}) is on a wall")
    for i, cp in enumerate(track.checkpoints):
        if track.is_wall(cp.x, cp.y):
            raise TrackError(f"{where}: checkpoint {i} centre ({cp.x}, {cp.y}) is on a wall")
