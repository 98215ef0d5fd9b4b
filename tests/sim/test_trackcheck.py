"""Track checks: every problem of a sidecar reported at once, each naming what is wrong.

Broken tracks are made in tmp folders from the small oval of ``conftest.write_track`` (a 100 px
road ring around an island) or from a copy of a bundled map's PNG with an edited JSON.
"""

import json
import math
import shutil

import numpy as np
import pytest

import sim
from sim.__main__ import main
from sim.car import CarParams
from sim.trackcheck import check_track, corner_step_reach
from sim.trackcheck.cuts import cross_section, drivable

CORNERS = CarParams(crash_test="corners")
SWEPT = CarParams(crash_test="swept")
OVAL_CHECKPOINTS = [
    {"x": 390, "y": 160, "radius": 50},
    {"x": 240, "y": 90, "radius": 50},
    {"x": 90, "y": 160, "radius": 50},
]


def edit(path, **changes):
    """Rewrite fields of a track JSON (None removes one) and return the path."""
    data = json.loads(path.read_text())
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    path.write_text(json.dumps(data))
    return path


def problems_of(path, params=CORNERS):
    """``(where, message)`` of every problem ``load_track`` reports (none: an empty list)."""
    try:
        sim.load_track(path, params)
    except sim.TrackError as exc:
        assert str(exc).startswith(str(path)), "the file name comes first"
        return [(p.where, p.message) for p in exc.problems]
    return []


def bundled_copy(tmp_path, name="map1_loop"):
    """A bundled map's PNG and JSON copied into tmp_path; returns the JSON's path."""
    from maps import MAPS_DIR

    shutil.copy(MAPS_DIR / f"{name}.png", tmp_path / f"{name}.png")
    return shutil.copy(MAPS_DIR / f"{name}.json", tmp_path / f"{name}.json")


def test_the_oval_passes_every_check(oval_path):
    assert problems_of(oval_path) == [] and problems_of(oval_path, SWEPT) == []


@pytest.mark.parametrize("name", sim.list_tracks())
@pytest.mark.slow
def test_every_bundled_map_passes_every_check(name):
    track = sim.load_track(name)
    assert check_track(track, CORNERS) == [] and check_track(track, SWEPT) == []


def test_an_off_centre_small_checkpoint_can_be_driven_around(track_writer, tmp_path):
    path = track_writer(tmp_path)
    small = {"x": 240, "y": 60, "radius": 20}  # top band y 40..140: room below it
    edit(path, checkpoints=[OVAL_CHECKPOINTS[0], small, OVAL_CHECKPOINTS[2]])
    [(where, message)] = problems_of(path)
    assert where == "checkpoints[1]"
    assert "does not cut the road from wall to wall" in message
    assert "a car can drive around it" in message and "radius of at least" in message


def test_a_checkpoint_spanning_the_road_off_centre_is_fine(track_writer, tmp_path):
    path = track_writer(tmp_path)
    wide = {"x": 240, "y": 70, "radius": 75}  # off-centre, but reaches both walls
    edit(path, checkpoints=[OVAL_CHECKPOINTS[0], wide, OVAL_CHECKPOINTS[2]])
    assert problems_of(path) == []


@pytest.mark.parametrize(
    "finish, end",
    [
        ([[200, 200], [200, 260]], "finish_line[0] (200.0, 200.0) lies in open road, 21 px"),
        ([[200, 180], [200, 250]], "finish_line[1] (200.0, 250.0) lies in open road"),
        ([[160, 230], [260, 230]], "finish_line[0] (160.0, 230.0) lies in open road"),  # along
    ],
    ids=["short at the top", "short at the bottom", "along the road"],
)
def test_a_finish_line_ending_in_open_road_is_named(track_writer, tmp_path, finish, end):
    path = edit(track_writer(tmp_path), finish_line=finish)
    [(where, message)] = problems_of(path)
    assert where == "finish_line" and "a car can drive around it" in message
    assert end in message


def test_a_finish_line_a_few_px_short_of_the_walls_cannot_be_passed(track_writer, tmp_path):
    """A car's centre stays >= 10 px from a wall, so a 5 px gap is no way around."""
    assert problems_of(edit(track_writer(tmp_path), finish_line=[[200, 185], [200, 275]])) == []


def test_a_wall_colour_matching_nothing_names_the_common_colours(track_writer, tmp_path):
    path = edit(track_writer(tmp_path), wall_color=[1, 2, 3])
    [(where, message)] = problems_of(path)
    assert where == "wall_color"
    assert "[1, 2, 3] occurs nowhere in oval.png, so every pixel is road" in message
    assert "[90, 90, 90] (55 %), [255, 255, 255] (45 %)" in message


def test_aspects_must_be_numbers(track_writer, tmp_path):
    aspects = {
        "total_distance": "lots",
        "straight_sections": 2.5,
        "turn_sections": True,
        "turn_sharpness": -1,
        "track_width": 80,
    }
    found = problems_of(edit(track_writer(tmp_path), aspects=aspects))
    assert [w for w, _ in found] == [
        "aspects.total_distance",
        "aspects.straight_sections",
        "aspects.turn_sections",
        "aspects.turn_sharpness",
    ]
    assert "got 'lots'" in found[0][1] and "whole number, got 2.5" in found[1][1]


@pytest.mark.slow
def test_absent_aspects_are_measured_from_the_centre_line_and_walls(tmp_path):
    path = edit(bundled_copy(tmp_path), aspects=None)
    measured, bundled = sim.load_track(path).aspects, sim.load_track("map1_loop").aspects
    assert measured["total_distance"] == pytest.approx(bundled["total_distance"], abs=2)
    assert measured["track_width"] == pytest.approx(bundled["track_width"], abs=1)
    assert measured["turn_sharpness"] == pytest.approx(bundled["turn_sharpness"], abs=1)
    keys = ("straight_sections", "turn_sections")
    assert [measured[k] for k in keys] == [bundled[k] for k in keys]


def test_the_start_needs_room_ahead(track_writer, tmp_path):
    path = track_writer(tmp_path, start=(410, 230, 0))  # east, 30 px from the bend's wall
    [(where, message)] = problems_of(path)
    assert where == "start" and message.startswith("no room ahead: 1 step(s) of 10 px")


def test_a_start_facing_a_wall_at_min_speed_two_steps_away_is_refused(track_writer, tmp_path):
    """Heading north from the bottom band: the first step is free, the second is not."""
    path = track_writer(tmp_path, start=(240, 212, 90))
    [(where, message)] = problems_of(path)
    assert where == "start" and "2 step(s) of 10 px" in message


def thin_island_track(track_writer, tmp_path):
    """The oval with an 8 px thick island: the two bands are separated by a thin wall."""
    checkpoints = [{**cp, "radius": 60} for cp in OVAL_CHECKPOINTS]
    return track_writer(
        tmp_path, inner=(140, 156, 200, 8), checkpoints=checkpoints, finish=[[200, 163], [200, 281]]
    )


@pytest.mark.slow
def test_thin_walls_are_a_problem_only_for_the_corner_test(track_writer, tmp_path):
    path = thin_island_track(track_writer, tmp_path)
    [(where, message)] = problems_of(path, CORNERS)
    assert where == "walls"
    assert f"thinner than {corner_step_reach(CORNERS):.1f} px" in message and ": 8 px" in message
    assert "crash_test='swept'" in message
    assert problems_of(path, SWEPT) == []


def test_the_step_reach_is_the_top_speed_plus_the_turn():
    """A corner 20 px from the centre moves by the 20 px step plus the 15-degree turn's chord
    (2 * 20 * sin 7.5 = 5.2 px), less where the two point different ways."""
    assert 20 < corner_step_reach(CORNERS) < 25.3
    assert corner_step_reach(CarParams(max_speed=30)) > 30


@pytest.mark.slow
def test_a_reversed_centre_line_is_named(tmp_path):
    path = bundled_copy(tmp_path)
    data = json.loads(path.read_text())
    line = data["centre_line"]
    edit(path, centre_line=line[:1] + line[1:][::-1])
    [(where, message)] = problems_of(path)
    assert where == "centre_line" and "in their order" in message


def test_every_problem_of_one_file_is_reported_at_once(track_writer, tmp_path):
    path = track_writer(tmp_path)
    data = json.loads(path.read_text())
    data.update(
        colour="red",
        finish_line=[[200, 200], [200, 260]],
        checkpoints=[
            OVAL_CHECKPOINTS[0],
            {"x": 240, "y": 60, "radius": 20},  # bypassable
            {"x": 5, "y": 5, "radius": 9},  # on the wall
        ],
    )
    data["aspects"]["turn_sections"] = "many"
    path.write_text(json.dumps(data))
    with pytest.raises(sim.TrackError) as caught:
        sim.load_track(path)
    assert [p.where for p in caught.value.problems] == [
        "file",
        "aspects.turn_sections",
        "checkpoints[2]",
        "checkpoints[1]",
        "finish_line",
    ]
    text = str(caught.value)
    assert text.startswith(f"{path}: 5 problems:\n") and "unknown field(s) ['colour']" in text
    assert "checkpoint 2 centre (5.0, 5.0) is on a wall" in text


def test_field_problems_are_all_reported_before_the_image_is_checked(track_writer, tmp_path):
    path = edit(
        track_writer(tmp_path),
        start={"x": 1, "y": 2, "angle": 7},
        checkpoints=[{"x": 1, "y": 2}, {"x": 1, "y": 2, "radius": -3}],
        wall_color=[300, 0, 0],
    )
    assert [w for w, _ in problems_of(path)] == [
        "start.angle",
        "checkpoints[0]",
        "checkpoints[1].radius",
        "wall_color",
    ]


@pytest.mark.slow
def test_check_command_prints_ok_with_a_summary_or_every_problem(
    track_writer, tmp_path, capsys, oval_path
):
    broken = edit(track_writer(tmp_path, name="broken"), wall_color=[1, 2, 3], aspects={})
    assert main(["check", str(oval_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{oval_path}: ok: lap ") and "width 80 px, 3 checkpoints" in out
    assert main(["check", str(oval_path), str(broken), "map1_loop"]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith(f"{oval_path}: ok")
    assert lines[1] == f"{broken}: 2 problems:"
    assert lines[2].startswith("  - aspects: missing ['total_distance'")
    assert lines[3].startswith("  - wall_color: [1, 2, 3] occurs nowhere in broken.png")
    assert lines[4].startswith("map1_loop: ok: lap 3867 px, width 140 px, 9 checkpoints")


def test_check_command_refuses_a_missing_file_and_takes_the_crash_test(
    track_writer, tmp_path, capsys
):
    assert main(["check", str(tmp_path / "absent.json")]) == 1
    assert "does not exist" in capsys.readouterr().out
    path = thin_island_track(track_writer, tmp_path)
    assert main(["check", "--crash-test", "swept", str(path)]) == 0
    assert main(["check", "--crash-test", "corners", str(path)]) == 1
    assert "walls: " in capsys.readouterr().out


def road_extent_one_ray(road, p, direction):
    """How many 1 px steps from ``p`` along ``direction`` stay on road: every step up to the
    map's diagonal at once (the first form of ``sim.trackcheck.cuts.road_extents``)."""
    h, w = road.shape
    t = np.arange(1, int(math.hypot(h, w)))
    xs = np.floor(p[0] + t * direction[0]).astype(int)
    ys = np.floor(p[1] + t * direction[1]).astype(int)
    inside = (xs >= 0) & (ys >= 0) & (xs < w) & (ys < h)
    ok = inside & road[np.clip(ys, 0, h - 1), np.clip(xs, 0, w - 1)]
    return int(np.argmin(ok)) if not ok.all() else len(t)


def cross_section_ray_by_ray(road, p, directions=36):
    """``cross_section`` as first written: one ray at a time, the first narrowest kept."""
    best = None
    for angle in np.arange(directions) * math.pi / directions:
        u = np.array([math.cos(angle), math.sin(angle)])
        ahead, back = road_extent_one_ray(road, p, u), road_extent_one_ray(road, p, -u)
        if best is None or ahead + back < best[0]:
            best = (ahead + back, p + ahead * u, p - back * u)
    return np.array(best[1:])


@pytest.mark.slow  # loads a bundled map: about 1 s when no other test of the file has
def test_cross_section_of_all_rays_at_once_equals_ray_by_ray():
    """Random roads from empty to nearly full (rays that end next to ``p``, in a later chunk
    or at the map's edge), points on and off the map, and a bundled map's eroded road at its
    centre-line samples, where equally narrow chords make the tie-break matter."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        h, w = (int(v) for v in rng.integers(1, 200, 2))
        road = rng.random((h, w)) > rng.choice([0.0, 0.001, 0.01, 0.2])
        p = rng.uniform(-5, (w + 5, h + 5))
        directions = int(rng.integers(1, 40))
        got, want = (
            cross_section(road, p, directions),
            cross_section_ray_by_ray(road, p, directions),
        )
        assert np.array_equal(got, want), (h, w, p, directions)
    track = sim.load_track("map3_sharp")
    road = drivable(track.wall, 8)
    for p in np.asarray(track.centre_line, dtype=float)[::60]:
        assert np.array_equal(cross_section(road, p), cross_section_ray_by_ray(road, p)), p
