"""The challenge track set: named sets, a disjoint held-out split, files the family remakes
byte for byte, and tracks that are lappable but not at top speed."""

import json
import math
from functools import cache

import numpy as np
import pytest

import sim
from sim.actions import STUDY_ACTIONS
from sim.baselines import follow_walls
from sim.car import Car, CarParams, Kinematics, apply_action, move
from sim.centreline import centre_line, lap_length
from sim.footprint import corner_pixel_offsets
from sim.track import resolve_track_json
from sim.trackcheck import mask_array, pixel_mask, wall_thickness
from sim.trackgen import TEST_SEEDS, TRAIN_SEEDS, challenge_specs, main

pytestmark = pytest.mark.slow  # end-to-end: seconds per test (-m 'not slow' skips)

TRAIN = [f"ch_train_{k:02d}" for k in range(6)]
TEST = [f"ch_test_{k:02d}" for k in range(6)]
TOP_SPEED_RADIUS = 20 / (2 * math.sin(math.radians(7.5)))  # 76.6 px


@cache
def loaded(name):
    """A track loaded (and so checked) once for this module."""
    return sim.load_track(name)


@cache
def family_specs(split):
    """``challenge_specs(split)``, drawn once for this module: a split's six draws take about
    5 s of CPU (hundreds of rejected draws), and the spec, regeneration and command tests all
    start from them; the specs are frozen dataclasses, so sharing them is read-only."""
    return tuple(challenge_specs(split))


def sidecar(name):
    """A shipped track's JSON document, read without loading the track."""
    return json.loads(resolve_track_json(name).read_text())


def test_track_sets_are_named_and_the_bundled_six_stay_the_default():
    assert sim.TRACK_SETS[:4] == ("bundled", "challenge", "challenge-train", "challenge-test")
    assert sim.track_sets() == list(sim.TRACK_SETS)
    assert len(sim.list_tracks()) == 6 and sim.list_tracks("bundled") == sim.list_tracks()
    assert sim.list_tracks("challenge-train") == TRAIN
    assert sim.list_tracks("challenge-test") == TEST
    assert sim.list_tracks("challenge") == TRAIN + TEST
    with pytest.raises(ValueError, match="unknown track set 'hard'; known: bundled, challenge"):
        sim.list_tracks("hard")


def test_challenge_tracks_load_by_name():
    track = sim.load_track("ch_test_00")
    assert track.name == "ch_test_00" and track.json_path.parent.name == "challenge"
    with pytest.raises(sim.TrackError, match="other sets: challenge"):
        sim.load_track("ch_test_99")


def test_training_and_test_tracks_come_from_disjoint_seeds():
    assert not set(TRAIN_SEEDS) & set(TEST_SEEDS)
    seeds = {}
    for name in TRAIN + TEST:
        seeds[name] = int(sidecar(name)["description"].split("seed ")[1].split(",")[0])
    assert [seeds[n] for n in TRAIN] == list(TRAIN_SEEDS)
    assert [seeds[n] for n in TEST] == list(TEST_SEEDS)


@pytest.mark.parametrize("split", ["train", "test"])
def test_committed_specs_are_what_the_family_draws_from_the_seeds(split):
    for spec in family_specs(split):
        expected = json.loads(json.dumps(spec.to_dict()))
        assert sidecar(spec.name)["generator"]["spec"] == expected, spec.name


def test_the_command_writes_the_set_byte_for_byte_and_its_preview(tmp_path, monkeypatch, capsys):
    """``--challenge`` regenerates every spec of both splits plus the preview: here one track
    of each split (``ch_train_00`` and ``ch_test_02``), whose files must equal the committed
    ones byte for byte; the other ten are covered by the spec test above, since the drawing
    is the same code for every spec."""
    import sim.trackgen.cli as cli

    chosen = {"train": family_specs("train")[:1], "test": family_specs("test")[2:3]}
    monkeypatch.setattr(cli, "challenge_specs", lambda split: list(chosen[split]))
    assert main(["--challenge", "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [
        "ch_test_02.json",
        "ch_test_02.png",
        "ch_train_00.json",
        "ch_train_00.png",
        "preview.png",
    ]
    assert str(tmp_path / "preview.png") in capsys.readouterr().out
    for name in ("ch_train_00", "ch_test_02"):
        committed = resolve_track_json(name)
        assert (tmp_path / f"{name}.json").read_bytes() == committed.read_bytes(), name
        png = committed.with_suffix(".png")
        assert (tmp_path / f"{name}.png").read_bytes() == png.read_bytes(), name


@pytest.mark.parametrize("name", TRAIN + TEST)
def test_every_challenge_track_passes_every_check(name):
    from sim.trackcheck import check_track

    track = loaded(name)
    assert check_track(track, CarParams(crash_test="corners")) == []
    assert check_track(track, CarParams(crash_test="swept")) == []


@pytest.mark.parametrize("name", TRAIN + TEST)
def test_challenge_tracks_have_hairpins_narrowing_and_thick_walls(name):
    track = loaded(name)
    spec = sidecar(name)["generator"]["spec"]
    assert min(spec["width"]) <= 60 and max(spec["width"]) >= 90  # narrowing sections
    tightest = 5729.6 / track.aspects["turn_sharpness"]  # radius of the sharpest 100 px
    assert tightest < 70 < TOP_SPEED_RADIUS
    assert max(spec["image_size"]) <= 1600 and min(spec["image_size"]) <= 900
    wall = track.wall
    start = (math.floor(track.start.x), math.floor(track.start.y))
    road = mask_array(pixel_mask(~wall).connected_component(start))  # not the grass
    edge = road & (np.roll(wall, 1, 0) | np.roll(wall, -1, 0) | np.roll(wall, 1, 1))
    ys, xs = np.nonzero(edge)
    assert wall_thickness(wall, xs, ys, 34).min() >= 32


def test_the_bundled_maps_have_no_turn_tighter_than_the_top_speed_circle():
    for name in sim.list_tracks():
        assert 5729.6 / sidecar(name)["aspects"]["turn_sharpness"] > TOP_SPEED_RADIUS


def pursue(track, look=15):
    """Steps a centre-line follower at the minimum speed needs for one lap, or None if it
    crashes; the crash test checks the four corners at five points along every step."""
    params = CarParams()
    kin, offsets = Kinematics.of(params), corner_pixel_offsets(Kinematics.of(params))
    line = centre_line(track)
    n, length = len(line), lap_length(line)
    car = Car.at(track.start.x, track.start.y, track.start.angle, params)
    i, travelled = int(np.argmin(np.hypot(*(line - car.center).T))), 0.0
    for step in range(int(3 * length / params.min_speed)):
        cx, cy = car.center
        window = (i + np.arange(-20, 60)) % n
        j = int(window[np.argmin(np.hypot(line[window, 0] - cx, line[window, 1] - cy))])
        travelled += ((j - i + n // 2) % n - n // 2) * length / n
        i = j
        if travelled >= length:
            return step
        tx, ty = line[(j + look) % n]
        diff = (math.degrees(math.atan2(cy - ty, tx - cx)) - car.angle + 180) % 360 - 180
        turn = 1 if diff > 7.5 else -1 if diff < -7.5 else 0
        action = next(a for a in STUDY_ACTIONS if a.turn == turn and a.accel <= 0)
        before = car.center
        apply_action(car, action, params)
        move(car, kin.dirs[car.angle // params.turn_step], track.width, track.height)
        k = car.angle // params.turn_step
        for t in np.linspace(0.2, 1.0, 5):
            x = math.floor(before[0] + (car.center[0] - before[0]) * t)
            y = math.floor(before[1] + (car.center[1] - before[1]) * t)
            if any(track.is_wall(x + ox, y + oy) for ox, oy in offsets[k]):
                return None
    return None


@pytest.mark.parametrize("name", TRAIN + TEST)
def test_every_challenge_track_can_be_lapped_at_the_minimum_speed(name):
    track = loaded(name)
    steps = pursue(track)
    assert steps is not None, f"the centre-line follower crashed on {name}"
    assert steps <= 1.1 * lap_length(centre_line(track)) / CarParams().min_speed


def test_the_wall_follower_crashes_at_a_hairpin_of_a_short_track():
    track = loaded("ch_train_00")
    env = sim.RaceEnv(track, max_steps=1000)
    obs, info = env.reset()
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(int(follow_walls(obs)[0]))
    assert terminated and info["laps"] == 0
    spec = sidecar("ch_train_00")["generator"]["spec"]
    narrow = [p for p, w in zip(spec["points"], spec["width"]) if w <= 60]  # hairpin corners
    assert min(math.dist((info["x"], info["y"]), p) for p in narrow) < 40


def test_challenge_images_are_small():
    for name in TRAIN + TEST:
        assert resolve_track_json(name).with_suffix(".png").stat().st_size < 60_000
    from maps import MAPS_DIR

    assert (MAPS_DIR / "challenge" / "preview.png").stat().st_size < 250_000
