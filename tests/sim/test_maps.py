"""Every bundled map is drivable: start, checkpoints and finish on one enclosed road, thick walls,
and the committed files are what the generator makes from the bundled specs."""

import json
import math
from collections import deque
from functools import cache

import numpy as np
import pytest

import sim
from sim.trackgen import BUNDLED_SPECS, generate_track
from sim.trackgen.draw import wall_mask

NAMES = ["map1_loop", "map2_curves", "map3_sharp", "map4_twists", "map5_narrow", "map6_long"]
CELL = 4
"""Flood fill on 4x4-pixel cells; a cell is open if any of its pixels is not wall, so a gap in a
wall shows up as a leak rather than being hidden."""
MIN_WALL = 32


def corners(x, y, angle):
    """The car's four corner points (20 px from its centre at heading +30, +150, +210, +330)."""
    return [
        (x + 20 * math.cos(math.radians(angle + d)), y - 20 * math.sin(math.radians(angle + d)))
        for d in (30, 150, 210, 330)
    ]


def flood(open_cells, start):
    """4-connected region of open cells reachable from ``start`` (row, col), by BFS."""
    seen = np.zeros_like(open_cells)
    seen[start] = True
    queue = deque([start])
    h, w = open_cells.shape
    while queue:
        r, c = queue.popleft()
        for rr, cc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= rr < h and 0 <= cc < w and open_cells[rr, cc] and not seen[rr, cc]:
                seen[rr, cc] = True
                queue.append((rr, cc))
    return seen


@cache
def road_of(name):
    """(track, road cells, full-resolution road mask) of a bundled map."""
    track = sim.load_track(name)
    h, w = track.wall.shape
    open_cells = ~track.wall.reshape(h // CELL, CELL, w // CELL, CELL).all(axis=(1, 3))
    cells = flood(open_cells, (int(track.start.y) // CELL, int(track.start.x) // CELL))
    road = ~track.wall & np.repeat(np.repeat(cells, CELL, axis=0), CELL, axis=1)
    return track, cells, road


def in_region(cells, x, y):
    return bool(cells[int(y) // CELL, int(x) // CELL])


def dilate_octagon(mask, radius):
    """Grow ``mask`` by about ``radius`` px: half the steps 8-neighbour, half 4-neighbour, which
    covers every pixel within Euclidean distance ``radius``."""
    out = mask.copy()
    for step in range(radius):
        grown = out.copy()
        grown[1:] |= out[:-1]
        grown[:-1] |= out[1:]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        if step % 2 == 0:
            grown[1:, 1:] |= out[:-1, :-1]
            grown[1:, :-1] |= out[:-1, 1:]
            grown[:-1, 1:] |= out[1:, :-1]
            grown[:-1, :-1] |= out[1:, 1:]
        out = grown
    return out


def test_bundled_maps_are_the_six_in_order():
    assert sim.list_tracks() == NAMES
    assert [s.name for s in BUNDLED_SPECS] == NAMES


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.slow
def test_start_checkpoints_and_finish_are_on_the_road(name):
    track, cells, _ = road_of(name)
    (x1, y1), (x2, y2) = track.finish_line
    points = [(track.start.x, track.start.y), ((x1 + x2) / 2, (y1 + y2) / 2)]
    points += [(cp.x, cp.y) for cp in track.checkpoints]
    for x, y in points:
        assert not track.is_wall(x, y) and in_region(cells, x, y), (x, y)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.slow
def test_car_fits_at_the_start_and_can_drive_ahead(name):
    track, _, _ = road_of(name)
    s = track.start
    assert s.angle % 15 == 0
    dx, dy = math.cos(math.radians(s.angle)), -math.sin(math.radians(s.angle))
    for k in range(6):  # five 20 px steps straight ahead
        x, y = s.x + 20 * k * dx, s.y + 20 * k * dy
        assert not any(track.is_wall(cx, cy) for cx, cy in corners(x, y, s.angle)), k


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.slow
def test_checkpoints_ahead_of_start_and_behind_finish(name):
    track, _, _ = road_of(name)
    s, first, last = track.start, track.checkpoints[0], track.checkpoints[-1]
    dx, dy = math.cos(math.radians(s.angle)), -math.sin(math.radians(s.angle))
    (x1, y1), (x2, y2) = track.finish_line
    fx, fy = (x1 + x2) / 2, (y1 + y2) / 2
    assert (first.x - s.x) * dx + (first.y - s.y) * dy > first.radius
    assert (last.x - fx) * dx + (last.y - fy) * dy < -last.radius
    assert math.hypot(x2 - x1, y2 - y1) == pytest.approx(track.aspects["track_width"], abs=2)
    assert 8 <= len(track.checkpoints) <= 16


@pytest.mark.slow  # a flood fill of each map: about 1 s
@pytest.mark.parametrize("name", NAMES)
def test_road_is_enclosed_by_walls(name):
    _, cells, _ = road_of(name)
    assert not (cells[0].any() or cells[-1].any() or cells[:, 0].any() or cells[:, -1].any())


@pytest.mark.parametrize("name", NAMES)
def test_walls_around_the_road_are_at_least_32_px_thick(name):
    track, _, road = road_of(name)
    rows, cols = np.nonzero(road)
    h, w = road.shape
    assert min(rows.min(), cols.min(), h - 1 - rows.max(), w - 1 - cols.max()) > MIN_WALL
    near = dilate_octagon(road, MIN_WALL)
    assert not np.any(near & ~road & ~track.wall), "grass closer than 32 px to the road"


@pytest.mark.parametrize("spec", BUNDLED_SPECS, ids=NAMES)
@pytest.mark.slow
def test_committed_maps_match_the_generator(spec):
    """The committed files are what ``python -m sim.trackgen --all`` makes now. The geometry is
    numpy only (exact); the painted walls may differ by a few edge pixels under another pygame's
    rasteriser, while any change to a spec moves thousands."""
    track = sim.load_track(spec.name)
    generated = generate_track(spec)
    assert np.mean(wall_mask(generated.surface) != track.wall) < 1e-4
    got, expected = dict(generated.aspects), dict(track.aspects)
    assert got.pop("track_width") == pytest.approx(expected.pop("track_width"), abs=1)
    assert got == expected
    assert [(c.x, c.y) for c in track.checkpoints] == [
        (c["x"], c["y"]) for c in generated.document["checkpoints"]
    ]
    assert [list(p) for p in track.centre_line] == generated.document["centre_line"]


@pytest.mark.parametrize("name", NAMES)
def test_sidecar_centre_line_runs_from_the_finish_through_every_checkpoint_in_order(name):
    """The stored centre line starts at the finish line's midpoint, is spaced ~10 px, measures
    the lap length of the aspects, and passes each checkpoint centre (they are placed on it) in
    driving order."""
    track = sim.load_track(name)
    line = np.asarray(track.centre_line)
    (x1, y1), (x2, y2) = track.finish_line
    assert line[0] == pytest.approx(((x1 + x2) / 2, (y1 + y2) / 2), abs=0.051)
    gaps = np.hypot(*np.diff(np.vstack([line, line[:1]]), axis=0).T)
    assert gaps.max() < 10.5 and np.median(gaps) == pytest.approx(10, abs=0.2)
    assert gaps.sum() == pytest.approx(track.aspects["total_distance"], rel=2e-3)
    nearest = [
        int(np.argmin(np.hypot(line[:, 0] - cp.x, line[:, 1] - cp.y))) for cp in track.checkpoints
    ]
    for cp, i in zip(track.checkpoints, nearest, strict=True):
        assert math.hypot(line[i, 0] - cp.x, line[i, 1] - cp.y) < 6
    assert nearest == sorted(nearest) and len(set(nearest)) == len(nearest)


def test_map_images_are_small():
    from maps import MAPS_DIR

    for png in [*(MAPS_DIR / f"{n}.png" for n in NAMES), MAPS_DIR / "preview.png"]:
        assert png.stat().st_size < 150_000, png


def test_the_checks_catch_a_thin_wall_and_a_gap():
    """The helpers above on a synthetic strip: a 20 px wall is too thin, a gap leaks."""
    wall = np.ones((200, 400), dtype=bool)
    wall[80:120, 40:360] = False  # road
    wall[50:60, 40:360] = False  # grass 20 px above the road
    road = ~wall & (np.arange(200)[:, None] >= 80)
    assert np.any(dilate_octagon(road, MIN_WALL) & ~road & ~wall)
    yy, xx = np.mgrid[-40:41, -40:41]
    disc = np.hypot(yy, xx) <= MIN_WALL
    dot = np.zeros((81, 81), dtype=bool)
    dot[40, 40] = True
    assert np.all(dilate_octagon(dot, MIN_WALL)[disc])
    wall[0:80, 200:202] = False  # a 2 px gap through the top wall to the border
    cells = flood(~wall.reshape(50, CELL, 100, CELL).all(axis=(1, 3)), (100 // CELL, 100 // CELL))
    assert cells[0].any()


def _readme():
    from maps import MAPS_DIR

    return (MAPS_DIR / "README.md").read_text(encoding="utf-8")


def test_readme_example_json_is_a_valid_track_file(tmp_path):
    from sim.track import parse_track_spec

    text = _readme()
    example = json.loads(text.split("```json\n", 1)[1].split("```", 1)[0])
    spec = parse_track_spec(example, tmp_path / "my_track.json")
    assert spec["start"].angle == 0 and len(spec["checkpoints"]) == 6


@pytest.mark.parametrize("name", NAMES)
def test_readme_table_shows_the_measured_aspects(name):
    row = next(line for line in _readme().splitlines() if line.startswith(f"| `{name}`"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    track = sim.load_track(name)
    a = track.aspects
    expected = [
        f"{a['total_distance']:.0f}",
        str(a["straight_sections"]),
        str(a["turn_sections"]),
        str(a["turn_sharpness"]),
        f"{a['track_width']:.0f}",
        str(len(track.checkpoints)),
    ]
    assert cells[2:] == expected
