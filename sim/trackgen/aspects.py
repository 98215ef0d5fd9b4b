"""The ``aspects`` track set: tracks that vary one of the study's five map aspects at a time.

The six bundled maps vary total distance, straight sections, turn sections, turn sharpness and
track width together, so no score difference between them can be put down to one aspect. This
family holds four aspects at a base value and moves the fifth to a low and a high value:
``asp_base`` plus ``asp_<aspect>_low`` and ``asp_<aspect>_high`` for each aspect, 11 tracks (the
base is the middle value of every aspect, so it is built once).

Every track is laid out *turtle-style*, as a list of pieces "straight of L px, then a corner
turning theta degrees on an arc of radius r" (``Piece``), for half a lap; the second half is the
first turned by 180 degrees, so the loop closes by symmetry. The control polygon's corners are
where the straights' extensions meet (``control_points``), and ``sim.trackgen`` rounds them back
into exactly those arcs. Half a lap is

    A, +45, m1, -45, B, +45, m2, -45, D, +90, C, +90

(degrees, + to the left): the start straight ``A``, two *jogs* (the road steps sideways by a
left-right pair), a corner, the side ``C`` and a corner. The aspects follow from the pieces:

* total distance: ``2 * (sum of straights + r * sum |theta|)``, set exactly by scaling the two
  structural straights ``A`` and ``C``;
* turn sections: 12 (6 corners per half; the jogs' corners alternate left and right, so two of
  them with no straight between stay two turns, an S-bend);
* straight sections: ``A`` and ``C`` always, plus each of ``m1``, ``B``, ``m2``, ``D`` that is
  ``LONG_STRAIGHT`` long rather than 0: 4, 8 or 12 with the turns unchanged;
* turn sharpness: every corner has radius ``r``; the 90-degree arcs are longer than 100 px, so
  the measured sharpness (the largest heading change over 100 px) is ``5729.6 / r``;
* track width: the road width ``w``.

Varying one aspect moves straight length between the pieces so that total distance stays put
(``A`` and ``C`` absorb it); nothing else changes. Each aspect *can* be varied alone with the
generator; what cannot be held is the *share* of the lap spent turning when the sharpness
changes (a gentler corner is a longer arc at the same distance), and the image size, which
follows the track (it does not enter the simulation). There are no random draws: each (aspect,
level) gives one spec, and one spec gives one track, byte for byte
(``python -m sim.trackgen --aspects`` rewrites ``maps/aspects/``).

Implements: the statistics-and-report issue, "track families that vary one aspect at a time,
holding the others" (the study, "Maps": its five aspects), with ``sim.trackgen``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.track import ASPECT_KEYS
from sim.trackgen.build import GeneratedTrack, generate_track
from sim.trackgen.geometry import EDGE_GRASS, centre_line, corner_radii
from sim.trackgen.spec import TrackSpec, TrackSpecError

ASPECTS = ASPECT_KEYS
"""The study's five aspects (``sim.track.ASPECT_KEYS``)."""
LEVELS = ("low", "high")
"""The two levels each aspect is moved to; the base is the middle one."""
LONG_STRAIGHT = 200.0
"""An optional straight that counts is this long (px); one that does not is 0 px."""
ASPECT_UNITS = {
    "total_distance": "px",
    "straight_sections": "count",
    "turn_sections": "count",
    "turn_sharpness": "deg per 100 px",
    "track_width": "px",
}
"""Each aspect's unit, as ``maps/README.md`` defines them."""


@dataclass(frozen=True)
class Piece:
    """A straight of ``straight`` px, then a corner turning ``turn`` degrees (left positive)."""

    straight: float
    turn: float


@dataclass(frozen=True)
class Design:
    """The design values of one aspects track (lengths in px).

    Attributes:
        distance: total distance of the closed centre line.
        optional: per jog, whether its middle straight and the straight after it are
            ``LONG_STRAIGHT`` long (True) or absent (False): ``(m1, after1, m2, after2, ...)``;
            the last jog's "after" is the straight before the 90-degree corner.
        radius: the arc radius of every corner.
        width: the road width.
        side_share: the share of the structural straight length given to the side ``C`` (the
            rest goes to the start straight ``A``).
    """

    distance: float = 5200.0
    optional: tuple[bool, ...] = (True, False, True, False)
    radius: float = 150.0
    width: float = 120.0
    side_share: float = 0.36

    @property
    def jogs(self) -> int:
        """Jogs per half lap: each adds a left and a right turn."""
        return len(self.optional) // 2

    def expected(self) -> dict[str, float]:
        """The aspects this design is built to have (``sim.trackgen.measure`` measures them)."""
        return {
            "total_distance": self.distance,
            "straight_sections": 2 * (2 + sum(self.optional)),
            "turn_sections": 2 * (2 + 2 * self.jogs),
            "turn_sharpness": round(math.degrees(100.0 / self.radius), 1),
            "track_width": self.width,
        }

    def half_lap(self) -> list[Piece]:
        """The pieces of half a lap, the structural straights ``A`` and ``C`` chosen so that
        the lap is ``distance`` long.

        Raises:
            TrackSpecError: when the distance is too short for the turns and straights asked
                for (``A`` or ``C`` would come out too short).
        """
        lengths = [LONG_STRAIGHT if on else 0.0 for on in self.optional]
        turns = [45.0, -45.0] * self.jogs + [90.0, 90.0]
        arcs = self.radius * sum(math.radians(abs(t)) for t in turns)
        structural = self.distance / 2 - arcs - sum(lengths)
        side = structural * self.side_share
        start = structural - side
        if side < 150.0 or start < 300.0:
            raise TrackSpecError(
                f"aspects design {self}: a lap of {self.distance:.0f} px leaves a start straight"
                f" of {start:.0f} px (needs >= 300) and a side of {side:.0f} px (needs >= 150)"
            )
        straights = [start, *lengths, side]  # before each corner, in driving order
        return [Piece(s, t) for s, t in zip(straights, turns, strict=True)]


def control_points(pieces: list[Piece], radius: float) -> np.ndarray:
    """The control polygon of a lap made of ``pieces`` twice over (the second half is the first
    turned by 180 degrees, so the loop closes), starting at the corner before the first
    straight, which heads east.

    Corner i sits where the straights before and after it meet, a tangent length
    ``r * tan(|theta| / 2)`` past the end of the straight, so that rounding it with radius ``r``
    (``sim.trackgen.geometry.corner_radii``) gives back exactly the pieces.
    """
    lap = pieces + pieces
    tangents = [radius * math.tan(math.radians(abs(p.turn)) / 2) for p in lap]
    points, heading, at = [], 0.0, np.zeros(2)
    for i, piece in enumerate(lap):
        points.append(at)
        step = tangents[i - 1] + piece.straight + tangents[i]
        direction = np.array([math.cos(math.radians(heading)), -math.sin(math.radians(heading))])
        at = at + step * direction
        heading += piece.turn
    return np.array(points)


def design_spec(design: Design, name: str, description: str) -> TrackSpec:
    """The ``TrackSpec`` of a design: its control polygon, moved so that the centre line keeps
    the generator's border, in an image just large enough to hold it."""
    points = control_points(design.half_lap(), design.radius)
    spec = TrackSpec(
        name=name,
        description=description,
        points=tuple(map(tuple, points)),
        corner_radius=design.radius,
        width=design.width,
        start_edge=0,
    )
    curve = centre_line(points, corner_radii(points, 0, spec), 0)
    border = design.width / 2 + spec.wall_thickness + EDGE_GRASS
    points = points - curve.min(axis=0) + border + 4.0
    size = np.ceil((np.ptp(curve, axis=0) + 2 * border + 8.0) / 10.0) * 10.0
    return replace(
        spec,
        points=tuple((round(float(x), 1), round(float(y), 1)) for x, y in points),
        image_size=(int(size[0]), int(size[1])),
        n_checkpoints=max(8, int(round(design.distance / 400.0))),
    )


BASE = Design()
"""The base track: every aspect at its middle value."""
VARIATIONS: dict[str, dict[str, Design]] = {
    "total_distance": {
        "low": replace(BASE, distance=3800.0),
        "high": replace(BASE, distance=6800.0),
    },
    "straight_sections": {
        "low": replace(BASE, optional=(False,) * 4),
        "high": replace(BASE, optional=(True,) * 4),
    },
    "turn_sections": {
        "low": replace(BASE, optional=(True, True)),
        "high": replace(BASE, optional=(True, False, True, False, False, False)),
    },
    "turn_sharpness": {
        "low": replace(BASE, radius=250.0),
        "high": replace(BASE, radius=90.0),
    },
    "track_width": {
        "low": replace(BASE, width=80.0),
        "high": replace(BASE, width=160.0),
    },
}
"""For each aspect, the low and high designs: the base with that one aspect moved."""

BASE_NAME = "asp_base"


def track_name(aspect: str, level: str) -> str:
    """The name of an aspects track: ``asp_base``, or ``asp_<aspect>_<low|high>``."""
    return BASE_NAME if level == "mid" else f"asp_{aspect}_{level}"


def aspect_designs() -> list[tuple[str | None, str, Design]]:
    """Every track of the set as ``(varied aspect, level, design)``, in name order: the base
    first (``(None, "mid", BASE)``), then each aspect's low and high."""
    rows: list[tuple[str | None, str, Design]] = [(None, "mid", BASE)]
    rows += [(aspect, level, VARIATIONS[aspect][level]) for aspect in ASPECTS for level in LEVELS]
    return rows


def aspect_spec(aspect: str | None, level: str, design: Design) -> TrackSpec:
    """The spec of one track of the set (``aspect`` None and level ``"mid"`` for the base)."""
    target = design.expected()
    what = (
        "every aspect at its middle value"
        if aspect is None
        else f"{aspect} {level} ({target[aspect]:g} {ASPECT_UNITS[aspect]}), the other four at"
        " the base's values"
    )
    return design_spec(design, track_name(aspect or "", level), f"Aspects set: {what}.")


def aspect_specs() -> list[TrackSpec]:
    """The specs of the set, in the order of ``aspect_designs``."""
    return [aspect_spec(*row) for row in aspect_designs()]


def family_record(aspect: str | None, level: str, design: Design) -> dict:
    """What a track's JSON says about its place in the family (``generator.family``): the
    family, the varied aspect (None for the base), its level and design value, and every
    aspect's design value."""
    target = design.expected()
    return {
        "name": "aspects",
        "varied": aspect,
        "level": level,
        "value": None if aspect is None else target[aspect],
        "design": target,
    }


def aspect_track(aspect: str | None, level: str, design: Design) -> GeneratedTrack:
    """One track of the set, generated, its JSON document carrying its ``family_record`` under
    ``generator.family``."""
    track = generate_track(aspect_spec(aspect, level, design))
    track.document["generator"]["family"] = family_record(aspect, level, design)
    return track


def aspect_tracks() -> list[GeneratedTrack]:
    """Every track of the set, generated, in the order of ``aspect_designs``."""
    return [aspect_track(*row) for row in aspect_designs()]
