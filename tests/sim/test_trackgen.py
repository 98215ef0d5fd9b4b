"""The track generator: determinism, measured aspects against hand-computed oracles, errors."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sim
from sim.trackgen import generate_track, main, write_track
from sim.trackgen.draw import wall_mask
from sim.trackgen.geometry import centre_line
from sim.trackgen.measure import (
    MIN_STRAIGHT_PX,
    centreline_aspects,
    cyclic_runs,
    label_samples,
    measure_width,
    resample_closed,
)
from sim.trackgen.spec import TrackSpec, TrackSpecError, spec_from_dict

SMALL = dict(image_size=(960, 540), width=60, wall_thickness=32, margin=20, n_checkpoints=6)


def circle(radius, n=3600, centre=(500.0, 500.0)):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)])


def stadium(straight, radius, n=1000):
    """Two straights of ``straight`` px joined by two half circles of ``radius``."""
    half = np.linspace(-np.pi / 2, np.pi / 2, n, endpoint=False)
    line = np.linspace(0, straight, n, endpoint=False)
    return np.vstack(
        [
            np.column_stack([line, np.zeros(n)]),
            np.column_stack([straight + radius * np.cos(half), radius + radius * np.sin(half)]),
            np.column_stack([straight - line, np.full(n, 2 * radius)]),
            np.column_stack([-radius * np.cos(half), radius - radius * np.sin(half)]),
        ]
    )


def test_circle_aspects():
    a = centreline_aspects(circle(300))
    assert a["total_distance"] == pytest.approx(2 * math.pi * 300, abs=0.5)
    assert (a["straight_sections"], a["turn_sections"]) == (0, 1)
    assert a["turn_sharpness"] == pytest.approx(math.degrees(100 / 300), abs=0.2)


@pytest.mark.parametrize("reverse", [False, True])
def test_stadium_aspects(reverse):
    points = stadium(600, 200)
    a = centreline_aspects(points[::-1] if reverse else points)
    assert a["total_distance"] == pytest.approx(1200 + 2 * math.pi * 200, abs=0.5)
    assert (a["straight_sections"], a["turn_sections"]) == (2, 2)
    assert a["turn_sharpness"] == pytest.approx(math.degrees(100 / 200), abs=0.2)


def test_short_straights_are_absorbed_into_one_turn():
    a = centreline_aspects(stadium(MIN_STRAIGHT_PX * 0.6, 200))
    assert (a["straight_sections"], a["turn_sections"]) == (0, 1)


def test_notch_turns_the_other_way_and_counts_separately():
    """A rectangle with a V notch in its bottom side: 7 corners, each its own turn (every edge
    leaves a straight), the notch's apex turning against the other six."""
    pts = np.array(
        [(0, 0), (1200, 0), (1200, 600), (800, 600), (600, 300), (400, 600), (0, 600)], float
    )
    centre = centre_line(pts, np.full(len(pts), 100.0), 0)
    a = centreline_aspects(centre)
    assert (a["straight_sections"], a["turn_sections"]) == (7, 7)
    signs = [label for label, _, _ in cyclic_runs(label_samples(resample_closed(centre, 5.0)))]
    assert sorted(signs).count(0) == 7 and signs.count(1) + signs.count(-1) == 7
    assert min(signs.count(1), signs.count(-1)) == 1


def test_measure_width_on_a_ring_mask():
    yy, xx = np.mgrid[0:800, 0:800]
    r = np.hypot(xx + 0.5 - 400, yy + 0.5 - 400)
    wall = ~((r >= 200) & (r < 280))
    assert measure_width(wall, circle(240, n=1500, centre=(400, 400))) == pytest.approx(80, abs=1)


def test_rounded_rectangle_track_matches_its_geometry(tmp_path):
    """An explicit rectangle with corner radius r: perimeter 2(W + H) - 8r + 2 pi r."""
    w, h, r = 600.0, 300.0, 80.0
    pts = ((180, 400), (180 + w, 400), (180 + w, 100), (180, 100))
    track = generate_track(TrackSpec(name="box", points=pts, corner_radius=r, **SMALL))
    a = track.aspects
    assert a["total_distance"] == pytest.approx(2 * (w + h) - 8 * r + 2 * math.pi * r, abs=1.0)
    assert (a["straight_sections"], a["turn_sections"]) == (4, 4)
    assert a["turn_sharpness"] == pytest.approx(math.degrees(100 / r), abs=0.5)
    assert a["track_width"] == pytest.approx(60, abs=1)
    assert track.document["start"] == {"x": 180 + w / 2 + 20, "y": 400.0, "angle": 0}
    line = np.asarray(track.document["centre_line"])  # from the finish, east along the bottom
    assert line[0] == pytest.approx((180 + w / 2 - 20, 400), abs=0.05)
    assert line[1] - line[0] == pytest.approx((10, 0), abs=0.1)
    assert line[:, 1].min() == pytest.approx(100, abs=0.1)


@pytest.mark.slow
def test_same_seed_same_files_and_other_seed_other_track(tmp_path):
    spec = TrackSpec(name="rnd", seed=5, n_points=7, corner_radius=150, **SMALL)
    paths = [write_track(generate_track(spec), tmp_path / d) for d in ("a", "b")]
    for first, second in zip(*paths, strict=True):
        assert first.read_bytes() == second.read_bytes()
    other = generate_track(TrackSpec(name="rnd", seed=6, n_points=7, corner_radius=150, **SMALL))
    assert other.document["checkpoints"] != json.loads(paths[0][1].read_text())["checkpoints"]


@pytest.mark.slow
def test_written_track_loads_and_keeps_its_spec(tmp_path):
    spec = TrackSpec(name="mine", seed=2, n_points=6, corner_radius=120, **SMALL)
    track = generate_track(spec)
    _, json_path = write_track(track, tmp_path)
    loaded = sim.load_track(json_path)
    assert loaded.name == "mine" and loaded.start.angle % 15 == 0
    assert loaded.aspects == track.aspects
    assert [list(p) for p in loaded.centre_line] == track.document["centre_line"]
    assert len(loaded.checkpoints) == 6 and loaded.checkpoints[0].radius == 30
    data = json.loads(json_path.read_text())
    assert spec_from_dict(data["generator"]["spec"]) == spec


@pytest.mark.slow
def test_cli_writes_a_users_track(tmp_path, capsys):
    spec_file = tmp_path / "spec.json"
    spec_file.write_text(json.dumps({"name": "user", "seed": 1, "n_points": 6, **SMALL}))
    assert main(["--spec", str(spec_file), "--out", str(tmp_path / "out")]) == 0
    assert sim.load_track(tmp_path / "out" / "user.json").name == "user"
    assert "user.png" in capsys.readouterr().out


def test_overlapping_track_raises_naming_what_to_change():
    """Two straights 200 px apart need width + 2 * wall + margin = 260 px."""
    pts = ((300, 800), (1600, 800), (1600, 600), (300, 600))
    with pytest.raises(TrackSpecError, match="within 200 px of itself.*'width'"):
        generate_track(TrackSpec(name="u", points=pts, corner_radius=100))


def test_corner_too_tight_for_the_road_raises():
    pts = ((300, 800), (1600, 800), (960, 200))
    with pytest.raises(TrackSpecError, match="'corner_radius'"):
        generate_track(TrackSpec(name="t", points=pts, corner_radius=60))


def test_start_edge_must_point_at_a_multiple_of_15_degrees():
    pts = ((300, 800), (1600, 760), (1600, 200), (300, 200))
    with pytest.raises(TrackSpecError, match="multiple of 15"):
        generate_track(TrackSpec(name="s", points=pts, start_edge=0))


@pytest.mark.parametrize(
    "field, value",
    [("wall_thickness", 20), ("seed", 1.5), ("width", float("nan")), ("n_checkpoints", 1)],
)
def test_bad_spec_fields_are_named(field, value):
    with pytest.raises(TrackSpecError, match=f"'{field}'"):
        spec_from_dict({"name": "x", "seed": 1, field: value}, "my.json")


def test_unknown_spec_field_is_named_with_the_file():
    with pytest.raises(TrackSpecError, match=r"my\.json.*\['widht'\]"):
        spec_from_dict({"name": "x", "seed": 1, "widht": 100}, "my.json")


@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_points=st.integers(4, 9),
    corner_radius=st.sampled_from([60.0, 120.0, 300.0]),
    wave=st.sampled_from([0.0, 0.3]),
)
@pytest.mark.slow
def test_any_seed_gives_a_drivable_track_or_a_named_error(seed, n_points, corner_radius, wave):
    try:
        spec = TrackSpec(
            name="p", seed=seed, n_points=n_points, corner_radius=corner_radius, wave=wave, **SMALL
        )
        track = generate_track(spec)
    except TrackSpecError as exc:
        assert "'" in str(exc)  # names a parameter
        return
    wall = wall_mask(track.surface)
    start = track.document["start"]
    assert start["angle"] in (0, 180)
    for cp in [start, *track.document["checkpoints"]]:
        assert not wall[int(cp["y"]), int(cp["x"])]
    assert track.aspects["track_width"] == pytest.approx(SMALL["width"], abs=1)
    assert track.aspects["turn_sections"] >= 1


def test_cli_reports_an_impossible_spec_with_its_file(tmp_path, capsys):
    spec_file = tmp_path / "over.json"
    pts = [[300, 800], [1600, 800], [1600, 600], [300, 600]]
    spec_file.write_text(json.dumps({"name": "u", "points": pts, "corner_radius": 100}))
    with pytest.raises(SystemExit) as stop:
        main(["--spec", str(spec_file), "--out", str(tmp_path / "out")])
    assert stop.value.code == 2
    assert "over.json" in capsys.readouterr().err and not (tmp_path / "out" / "u.json").exists()


def test_per_corner_widths_hold_on_arcs_and_change_linearly_between():
    """A rectangle whose two left corners are 60 px wide and two right ones 100 px wide: the
    road is 60 / 100 px on those arcs, and in between changes at a steady rate."""
    from sim.trackgen.build import plan_track
    from sim.trackgen.geometry import traced_polyline

    pts = ((200, 420), (760, 420), (760, 120), (200, 120))
    spec = TrackSpec(
        name="w",
        points=pts,
        corner_radius=80,
        width=(60, 100, 100, 60),
        **{k: v for k, v in SMALL.items() if k != "width"},
    )
    plan = plan_track(spec)
    _, spans = traced_polyline(plan.points, plan.radii, plan.start_edge)
    length = np.sum(np.linalg.norm(np.diff(plan.centre, axis=0, append=plan.centre[:1]), axis=1))
    s = np.arange(len(plan.centre)) * (length / len(plan.centre))
    for corner, width in enumerate(spec.width):
        a, b = spans[corner]
        assert np.all(plan.widths[(s > a + 1) & (s < b - 1)] == width)
    right = (s > spans[1][1] + 1) & (s < spans[2][0] - 1)  # the right edge: 100 to 100
    assert np.all(plan.widths[right] == 100)
    top = (s > spans[2][1]) & (s < spans[3][0])  # the top edge: 100 down to 60, linearly
    assert np.ptp(np.diff(plan.widths[top])) < 1e-9 and plan.widths[top][0] > plan.widths[top][-1]
    track = generate_track(spec)
    assert (
        track.document["checkpoints"][0]["radius"] in {30.0, 50.0}
        or 30
        <= min(c["radius"] for c in track.document["checkpoints"])
        < max(c["radius"] for c in track.document["checkpoints"])
        <= 50
    )


def test_a_taper_steeper_than_the_limit_is_refused():
    pts = ((200, 650), (1000, 650), (1000, 250), (200, 250))
    big = {k: v for k, v in SMALL.items() if k not in ("width", "image_size")}
    widths = (40, 40, 240, 240)  # 40 -> 240 px over the right edge's 100 px of straight
    with pytest.raises(TrackSpecError, match="'width': the road changes from 40 px"):
        generate_track(
            TrackSpec(
                name="t", points=pts, corner_radius=150, width=widths, image_size=(1200, 800), **big
            )
        )


def test_parts_passing_close_may_share_one_wall_but_not_a_thin_one():
    """Two straights 110 px apart with 60 px roads: a negative margin lets them share the 50 px
    of wall between them (their 40 px bands overlap); a margin that would leave less than 32 px
    is refused."""
    pts = ((180, 400), (780, 400), (780, 290), (180, 290))
    base = {**SMALL, "wall_thickness": 40}
    with pytest.raises(TrackSpecError, match="passes within 110 px"):
        generate_track(TrackSpec(name="s", points=pts, corner_radius=80, **base))
    shared = generate_track(
        TrackSpec(name="s", points=pts, corner_radius=80, **{**base, "margin": -40})
    )
    wall = wall_mask(shared.surface)
    assert wall[321:370, 480].all() and not wall[318, 480] and not wall[372, 480]
    with pytest.raises(TrackSpecError, match="'margin'"):
        TrackSpec(name="s", points=pts, **{**base, "margin": -50})
