"""The swept crash test: no tunnelling through thin walls or past pointed tips."""

import numpy as np
import pytest

import sim
from sim.car import CarParams
from sim.track import Checkpoint, Pose, Track


def corridor(obstacle, height=200, length=700):
    """A straight corridor, road rows 40..height-40, driving east, with ``obstacle`` walls."""
    wall = np.ones((height, length), dtype=bool)
    wall[40 : height - 40, 20 : length - 20] = False
    obstacle(wall)
    y = height / 2
    return Track(
        name="corridor",
        image_path=None,
        json_path=None,
        wall=wall,
        start=Pose(80.0, y, 0),
        checkpoints=(Checkpoint(length - 100.0, y, 40.0),),
        finish_line=((60.0, 45.0), (60.0, height - 45.0)),
        wall_color=(255, 255, 255),
        aspects={},
        centre_line=((60.0, y), (length - 60.0, y), (length / 2, y + 1)),
    )


def thin_wall(wall):
    wall[40:160, 300] = True  # one pixel thick, wall to wall


def pointed_tip(wall):
    wall[98:103, 300:420] = True  # a 5 px spike along the car's path, between its corners


def diagonal_thin_wall(wall):
    for i in range(120):
        wall[40 + i, 250 + i // 2] = True  # a 1 px line at a slant, 8-connected


def drive_east(track, crash_test, steps=60):
    env = sim.RaceEnv(track, params=CarParams(crash_test=crash_test), max_steps=steps)
    env.reset()
    furthest = 0.0  # the furthest a car got without crashing
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(0)  # speed up: 12, 14, ... 20 px/step
        if info["crashed"]:
            break
        furthest = info["x"]
        if terminated or truncated:
            break
    return info, furthest


@pytest.mark.parametrize("obstacle", [thin_wall, pointed_tip, diagonal_thin_wall])
def test_swept_test_stops_the_car_before_any_wall_pixel(obstacle):
    track = corridor(obstacle)
    info, furthest = drive_east(track, "swept")
    assert info["crashed"]
    band = track.wall[100 - 11 : 100 + 12, 21:-21]  # the rows the car's body covers
    first_wall_x = np.nonzero(band.any(axis=0))[0][0] + 21
    nose = furthest + 0.5 * 40 * np.cos(np.radians(30))
    assert nose < first_wall_x < nose + 20 + 2  # never got there, crashed on the step that would


@pytest.mark.parametrize("obstacle", [thin_wall, pointed_tip])
def test_the_studys_corner_test_lets_the_car_through(obstacle):
    """What the swept test fixes: corners tested at the end of each step jump a 1 px wall and
    straddle a spike."""
    info, furthest = drive_east(corridor(obstacle), "corners")
    assert furthest > 430  # alive, past the wall or the spike


def test_batch_race_uses_the_same_swept_test():
    track = corridor(thin_wall)
    batch = sim.BatchRace(track, 3)
    batch.reset()
    env = sim.RaceEnv(track)
    env.reset()
    for _ in range(40):
        _, _, term, _, binfo = batch.step(np.zeros(3, dtype=np.int64))
        if env.car.alive:
            _, _, te, _, info = env.step(0)
            assert te == term[0] and info["x"] == binfo["x"][0]
    assert term.all()


def test_unknown_crash_test_is_a_clear_error():
    with pytest.raises(ValueError, match="crash_test"):
        CarParams(crash_test="pixels")
