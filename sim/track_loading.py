"""Loading a track: its JSON sidecar and PNG read (``sim.track``), then checked
(``sim.trackcheck``), with a small in-process cache of the tracks loaded.

Its own module because the checks need ``Track`` (and ``sim.centreline``, which needs it too):
``sim.track`` defines what a track is, ``sim.trackcheck`` what a usable one is, and this module,
above both, what ``load_track`` returns.

Implements: the study, "Simulator" (a track is an image with a sidecar of what it cannot say).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from sim import trackcheck
from sim.car import CarParams
from sim.errors import TrackError
from sim.fileio import read_json
from sim.track import GEOMETRY_KEYS, Track, parse_track_fields, read_wall_mask, resolve_track_json

_LOADED: dict[tuple, tuple[tuple, Track]] = {}
_LOADED_LIMIT = 32


def load_track(name_or_path: str | Path, params: CarParams | None = None) -> Track:
    """Load a bundled track by name (see ``list_tracks()``) or any track by its JSON path.

    A track loaded before, whose JSON and image files have not changed since (same size and
    modification time), is returned from a small in-process cache: the checks run once.

    Every problem of the file is collected first (``parse_track_fields``, the image, then
    ``sim.trackcheck.check_track`` for the car ``params``, default ``CarParams()``) and
    reported in one ``TrackError``. Absent ``aspects`` are measured from the centre line and
    the walls.

    Raises:
        TrackError: naming the file, then every problem with the field it concerns (missing
            image, bad JSON, missing, unknown or mistyped fields, a start pose that leaves no
            room, a checkpoint or finish line a car can drive around, ...); its ``problems``
            attribute lists them.
    """
    json_path = resolve_track_json(name_or_path)
    key = (str(json_path.resolve()), params)
    stamp = _file_stamp(json_path)
    cached = _LOADED.get(key)
    if cached is not None and cached[0] == (stamp, _file_stamp(cached[1].image_path)):
        return cached[1]
    track = _load_track_file(json_path, params)
    while len(_LOADED) >= _LOADED_LIMIT:
        _LOADED.pop(next(iter(_LOADED)))
    _LOADED[key] = ((stamp, _file_stamp(track.image_path)), track)
    return track


def _file_stamp(path: Path | None) -> tuple[int, int] | None:
    try:
        st = Path(path).stat() if path is not None else None
    except OSError:
        return None
    return None if st is None else (st.st_size, st.st_mtime_ns)


def _load_track_file(json_path: Path, params: CarParams | None) -> Track:
    """``load_track`` without the cache."""
    data = read_json(json_path, "track file")
    spec, problems = parse_track_fields(data)
    wall = None
    if spec.get("image") is not None and spec.get("wall_color") is not None:
        image_path = (json_path.parent / spec["image"]).resolve()
        wall = read_wall_mask(image_path, spec["wall_color"], problems)
    if wall is None or any(spec.get(k) is None for k in GEOMETRY_KEYS):
        raise TrackError.listing(json_path, problems)
    track = Track(
        name=spec["name"] or json_path.stem,
        image_path=image_path,
        json_path=json_path,
        wall=wall,
        start=spec["start"],
        checkpoints=spec["checkpoints"],
        finish_line=spec["finish_line"],
        wall_color=spec["wall_color"],
        aspects=spec["aspects"] if spec["aspects"] is not None else {},
        description=spec["description"],
        centre_line=spec["centre_line"],
    )
    if "aspects" not in data:
        track = replace(track, aspects=trackcheck.measured_aspects(track))
    problems += trackcheck.check_track(track, params if params is not None else CarParams())
    if problems:
        raise TrackError.listing(json_path, problems)
    return track
