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

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sim.errors import TrackError, TrackProblem

ASPECT_KEYS = (
    "total_distance",
    "straight_sections",
    "turn_sections",
    "turn_sharpness",
    "track_width",
)
REQUIRED_KEYS = ("name", "image", "start", "checkpoints", "finish_line", "wall_color")
OPTIONAL_KEYS = ("aspects", "description", "generator", "centre_line")
GEOMETRY_KEYS = ("image", "start", "checkpoints", "finish_line", "wall_color")
"""Fields without which no ``Track`` can be built, so the image and road cannot be checked."""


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
        aspects: the study's five map aspects (see ``ASPECT_KEYS``), measured when the sidecar
            has none.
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


TRACK_SETS = ("bundled", "challenge", "challenge-train", "challenge-test", "aspects")
"""The named sets of tracks shipped in ``maps/``: the six bundled maps, the ``challenge``
set (``maps/challenge/``, made by ``sim.trackgen.challenge``) with its training and held-out
test tracks, and the ``aspects`` set (``maps/aspects/``, made by ``sim.trackgen.aspects``):
a base track and, for each of the five aspects, a low and a high track with the other four
held at the base's values."""

_SET_FILES = {
    "bundled": ("", "*.json"),
    "challenge-train": ("challenge", "ch_train_*.json"),
    "challenge-test": ("challenge", "ch_test_*.json"),
    "aspects": ("aspects", "asp_*.json"),
}
ASPECT_SET_ORDER = ("base", *ASPECT_KEYS)
"""The ``aspects`` set's documented order: the base, then each aspect's low and high track."""


def track_sets() -> list[str]:
    """The names ``list_tracks`` accepts (``TRACK_SETS``)."""
    return list(TRACK_SETS)


def list_tracks(track_set: str = "bundled") -> list[str]:
    """Names of the tracks of a set (``TRACK_SETS``), in their documented order: the bundled
    maps (``maps/*.json``, sorted) by default; ``"challenge"`` is its training tracks, then its
    test tracks; ``"aspects"`` is ``asp_base``, then each aspect's low and high track, in the
    order of ``ASPECT_KEYS``.

    Raises:
        ValueError: for an unknown set name, listing the known ones.
    """
    if track_set == "challenge":
        return list_tracks("challenge-train") + list_tracks("challenge-test")
    if track_set not in _SET_FILES:
        raise ValueError(f"unknown track set {track_set!r}; known: {', '.join(TRACK_SETS)}")
    folder, pattern = _SET_FILES[track_set]
    names = sorted(p.stem for p in (maps_dir() / folder).glob(pattern))
    if track_set == "aspects":
        names.sort(key=_aspect_order)
    return names


def _aspect_order(name: str) -> tuple[int, int, str]:
    """Sort key of an ``aspects`` track name: base first, then by aspect, low before high."""
    rest = name.removeprefix("asp_")
    for rank, aspect in enumerate(ASPECT_SET_ORDER):
        if rest == aspect or rest.startswith(aspect + "_"):
            return rank, 0 if rest.endswith("_low") else 1, name
    return len(ASPECT_SET_ORDER), 0, name


def resolve_track_json(name_or_path: str | Path) -> Path:
    """Find a track's JSON: a shipped track's name (any set), or a path to a JSON file."""
    candidate = Path(name_or_path)
    if candidate.suffix.lower() == ".json" or candidate.exists():
        if candidate.is_symlink() and not candidate.exists():
            raise TrackError(
                f"track file {candidate} is a symbolic link that leads nowhere (a loop or a "
                "missing target)"
            )
        if not candidate.is_file():
            raise TrackError(f"track file {candidate} does not exist")
        return candidate
    for folder in dict.fromkeys(folder for folder, _ in _SET_FILES.values()):
        shipped = maps_dir() / folder / f"{name_or_path}.json"
        if shipped.is_file():
            return shipped
    raise TrackError(
        f"unknown track {str(name_or_path)!r}; bundled tracks: {', '.join(list_tracks())};"
        f" other sets: {', '.join(TRACK_SETS[1:])} (sim.list_tracks(set)); or pass the path of"
        " a track's .json file"
    )


def read_wall_mask(
    image_path: Path, wall_color: tuple[int, int, int], problems: list[TrackProblem]
) -> np.ndarray | None:
    """The wall mask of a PNG, or None with a problem added when it is missing or unreadable."""
    try:
        return load_wall_mask(image_path, wall_color, image_path)
    except TrackError as exc:
        problems.append(TrackProblem("image", str(exc).split(": ", 1)[1]))
        return None


def load_wall_mask(image_path: Path, wall_color: tuple[int, int, int], source: Path) -> np.ndarray:
    """Read a PNG and return a boolean (height, width) array, True where pixels are wall."""
    if not image_path.is_file():
        raise TrackError(f"{source}: image {image_path} does not exist")
    rgb = read_rgb(image_path, source)
    # one comparison per channel, not np.all over the last axis: 10 against 85 ms for
    # map1_loop's 1920 x 1080 image (timeit, 20 calls each)
    r, g, b = wall_color
    wall = (rgb[..., 0] == r) & (rgb[..., 1] == g) & (rgb[..., 2] == b)
    return np.ascontiguousarray(wall.T)


MAX_IMAGE_PIXELS = 3840 * 2160
"""The largest track image read (4K UHD, 8.3 M pixels: its tables take about 600 MB in memory);
``NEATQ_MAX_IMAGE_PIXELS`` raises it. Checked from the PNG header, before any decoding."""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_SIGNATURES = {
    b"\xff\xd8\xff": "JPEG",
    b"GIF8": "GIF",
    b"BM": "BMP",
    b"RIFF": "WebP",
    b"<svg": "SVG",
    b"<?xml": "XML (SVG?)",
    b"II*\x00": "TIFF",
    b"MM\x00*": "TIFF",
}
"""The first bytes of the formats a renamed file most often is, to name it in the error."""


def max_image_pixels() -> int:
    """``MAX_IMAGE_PIXELS``, or ``NEATQ_MAX_IMAGE_PIXELS`` when that is set."""
    import os

    raw = os.environ.get("NEATQ_MAX_IMAGE_PIXELS")
    if raw is None:
        return MAX_IMAGE_PIXELS
    try:
        return int(raw)
    except ValueError:
        raise ValueError(f"NEATQ_MAX_IMAGE_PIXELS must be a whole number, got {raw!r}") from None


def check_png_header(image_path: Path, source: Path) -> tuple[int, int]:
    """The (width, height) of a PNG from its header, refusing a file that is not a PNG (a
    JPEG renamed .png would lose wall pixels to its compression) or one larger than
    ``max_image_pixels()``, before anything is decoded."""
    with open(image_path, "rb") as f:
        head = f.read(33)
    if not head.startswith(PNG_SIGNATURE) or head[12:16] != b"IHDR":
        kind = next((k for sig, k in _SIGNATURES.items() if head.lstrip().startswith(sig)), None)
        found = "not a PNG" if kind is None else f"a {kind} file"
        raise TrackError(
            f"{source}: image {image_path} must be a PNG (lossless), but its content is {found}"
        )
    width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    limit = max_image_pixels()
    if width * height > limit:
        raise TrackError(
            f"{source}: image {image_path} is {width} x {height} = {width * height:,} pixels, "
            f"more than the limit of {limit:,} (set NEATQ_MAX_IMAGE_PIXELS to allow it)"
        )
    return width, height


def read_rgb(image_path: Path, source: Path) -> np.ndarray:
    """The image's pixels as a (width, height, 3) uint8 array (pygame's axis order), from a
    PNG within the size limit (``check_png_header``)."""
    import pygame

    check_png_header(image_path, source)
    try:
        surface = pygame.image.load(str(image_path))
    except pygame.error as exc:
        raise TrackError(f"{source}: cannot read image {image_path}: {exc}") from exc
    return pygame.surfarray.array3d(surface)


class _Fields:
    """Collects the problems of one sidecar while its fields are parsed."""

    def __init__(self) -> None:
        self.problems: list[TrackProblem] = []

    def fail(self, where: str, message: str) -> None:
        self.problems.append(TrackProblem(where, message))

    def number(self, value: Any, where: str) -> float | None:
        number = isinstance(value, int | float) and not isinstance(value, bool)
        try:
            finite = number and math.isfinite(float(value))
        except OverflowError:  # an int beyond float range, e.g. 10**400
            finite = False
        if not finite:
            shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
            self.fail(where, f"must be a finite number, got {shown}")
            return None
        return float(value)

    def point(self, value: Any, where: str) -> tuple[float, float] | None:
        if not isinstance(value, list | tuple) or len(value) != 2:
            self.fail(where, f"must be a point [x, y], got {value!r}")
            return None
        x, y = self.number(value[0], where + "[0]"), self.number(value[1], where + "[1]")
        return None if x is None or y is None else (x, y)

    def start(self, value: Any) -> Pose | None:
        if not isinstance(value, dict) or set(value) != {"x", "y", "angle"}:
            self.fail("start", f'must be {{"x": .., "y": .., "angle": ..}}, got {value!r}')
            return None
        x, y = self.number(value["x"], "start.x"), self.number(value["y"], "start.y")
        angle = value["angle"]
        if isinstance(angle, bool) or not isinstance(angle, int) or angle % 15 != 0:
            self.fail("start.angle", f"must be an integer multiple of 15, got {angle!r}")
            return None
        return None if x is None or y is None else Pose(x, y, angle % 360)

    def checkpoints(self, value: Any) -> tuple[Checkpoint, ...] | None:
        if not isinstance(value, list) or not value:
            self.fail("checkpoints", "must be a non-empty list of {x, y, radius}")
            return None
        out = []
        for i, cp in enumerate(value):
            key = f"checkpoints[{i}]"
            if not isinstance(cp, dict) or set(cp) != {"x", "y", "radius"}:
                self.fail(key, f'must be {{"x": .., "y": .., "radius": ..}}, got {cp!r}')
                continue
            x, y = self.number(cp["x"], key + ".x"), self.number(cp["y"], key + ".y")
            radius = self.number(cp["radius"], key + ".radius")
            if radius is not None and radius <= 0:
                self.fail(key + ".radius", f"must be positive, got {radius}")
                radius = None
            if x is not None and y is not None and radius is not None:
                out.append(Checkpoint(x, y, radius))
        return tuple(out) if len(out) == len(value) else None

    def finish_line(self, value: Any) -> tuple[tuple[float, float], tuple[float, float]] | None:
        if not isinstance(value, list | tuple) or len(value) != 2:
            self.fail("finish_line", f"must be [[x1, y1], [x2, y2]], got {value!r}")
            return None
        a, b = self.point(value[0], "finish_line[0]"), self.point(value[1], "finish_line[1]")
        if a is not None and a == b:
            self.fail("finish_line", f"its two ends are the same point {list(a)}")
            return None
        return None if a is None or b is None else (a, b)

    def wall_color(self, value: Any) -> tuple[int, int, int] | None:
        ok = isinstance(value, list | tuple) and len(value) == 3
        ok = ok and all(type(c) is int and 0 <= c <= 255 for c in value)
        if not ok:
            self.fail("wall_color", f"must be [r, g, b] with ints 0..255, got {value!r}")
            return None
        return (int(value[0]), int(value[1]), int(value[2]))

    def aspects(self, value: Any) -> dict[str, Any] | None:
        if not isinstance(value, dict):
            self.fail("aspects", f"must be an object with keys {list(ASPECT_KEYS)}")
            return None
        missing = [k for k in ASPECT_KEYS if k not in value]
        unknown = [k for k in value if k not in ASPECT_KEYS]
        if missing or unknown:
            self.fail(
                "aspects", f"missing {missing} / unknown {unknown}; expected {list(ASPECT_KEYS)}"
            )
        return dict(value)

    def centre_line(self, value: Any) -> tuple[tuple[float, float], ...] | None:
        if not isinstance(value, list) or len(value) < 3:
            self.fail("centre_line", "must be a list of at least 3 points [x, y]")
            return None
        points = [self.point(p, f"centre_line[{i}]") for i, p in enumerate(value)]
        known = [p for p in points if p is not None]
        return tuple(known) if len(known) == len(points) else None

    def text(self, value: Any, where: str, empty_ok: bool = False) -> str | None:
        if not isinstance(value, str) or not (value or empty_ok):
            kind = "a string" if empty_ok else "a non-empty string"
            self.fail(where, f"must be {kind}, got {value!r}")
            return None
        return value


def parse_track_fields(data: Any) -> tuple[dict[str, Any], list[TrackProblem]]:
    """Typed values of a track JSON document and the problems of its fields, all of them.

    A field with a problem maps to None (an absent optional field too); ``aspects`` keys are
    checked here, their values by ``sim.trackcheck.check_track``.
    """
    fields = _Fields()
    if not isinstance(data, dict):
        fields.fail("file", f"a track file must hold a JSON object, got {type(data).__name__}")
        return {}, fields.problems
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        fields.fail("file", f"missing field(s) {missing}; required: {list(REQUIRED_KEYS)}")
    unknown = [k for k in data if k not in REQUIRED_KEYS + OPTIONAL_KEYS]
    if unknown:
        allowed = list(REQUIRED_KEYS + OPTIONAL_KEYS)
        fields.fail("file", f"unknown field(s) {unknown}; allowed: {allowed}")
    parsers = {
        "name": lambda v: fields.text(v, "name"),
        "image": lambda v: fields.text(v, "image"),
        "description": lambda v: fields.text(v, "description", empty_ok=True),
        "start": fields.start,
        "checkpoints": fields.checkpoints,
        "finish_line": fields.finish_line,
        "wall_color": fields.wall_color,
        "aspects": fields.aspects,
        "centre_line": fields.centre_line,
    }
    spec = {key: parse(data[key]) if key in data else None for key, parse in parsers.items()}
    spec["description"] = spec["description"] or ""
    return spec, fields.problems


def parse_track_spec(data: Any, path: Path) -> dict[str, Any]:
    """Validate a track JSON document and convert it to typed values.

    Raises:
        TrackError: naming ``path`` and every problem of the document's fields.
    """
    spec, problems = parse_track_fields(data)
    if problems:
        raise TrackError.listing(path, problems)
    return spec
