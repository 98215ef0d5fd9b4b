import math

import pytest

import sim
from sim.actions import STUDY_ACTIONS, check_action
from sim.car import (
    Car,
    CarParams,
    Kinematics,
    apply_action,
    corners,
    heading_index,
    move,
    unit_vector,
)


def test_study_action_list_is_the_six_of_the_study():
    names = [a.name for a in STUDY_ACTIONS]
    assert names == [
        "speed_up",
        "turn_left",
        "turn_right",
        "slow_down",
        "turn_left_speed_up",
        "turn_right_speed_up",
    ]


def test_speed_is_clipped_to_limits_and_changes_by_two():
    p = CarParams()
    car = Car.at(100, 100, 0, p)
    assert car.speed == 10
    apply_action(car, STUDY_ACTIONS[3], p)  # slow down at the minimum stays at 10
    assert car.speed == 10
    for expected in (12, 14, 16, 18, 20, 20):
        apply_action(car, STUDY_ACTIONS[0], p)
        assert car.speed == expected


def test_angle_changes_in_steps_of_15_and_wraps():
    p = CarParams()
    car = Car.at(100, 100, 0, p)
    apply_action(car, STUDY_ACTIONS[2], p)  # right
    assert car.angle == 345
    apply_action(car, STUDY_ACTIONS[4], p)  # left + speed up
    assert (car.angle, car.speed) == (0, 12)


def test_move_follows_heading_convention_and_adds_distance():
    car = Car.at(100, 100, 90, CarParams())  # 90 degrees is up the screen (y decreases)
    move(car, unit_vector(90), 1000, 1000)
    assert car.center == (100.0, 90.0) and car.distance == 10
    car = Car.at(100, 100, 180, CarParams())
    move(car, unit_vector(180), 1000, 1000)
    assert car.center == (90.0, 100.0)


def test_move_clamps_to_the_map():
    car = Car.at(25, 25, 135, CarParams())
    move(car, unit_vector(135), 1000, 1000)
    assert car.position == [0.0, 0.0]


def test_unit_vectors_are_exact_on_axes():
    assert unit_vector(0) == (1.0, 0.0)
    assert unit_vector(90) == (0.0, -1.0)
    assert unit_vector(270) == (0.0, 1.0)
    assert unit_vector(30)[1] == -0.5
    dx, dy = unit_vector(45)
    assert math.isclose(dx, math.sqrt(0.5)) and math.isclose(dy, -math.sqrt(0.5))


def test_corners_are_half_size_from_centre_at_30_150_210_330():
    p = CarParams()
    kin = Kinematics.of(p)
    car = Car.at(100, 100, 0, p)
    got = corners(car, kin, p.turn_step)
    want = [
        (100 + 20 * math.cos(math.radians(a)), 100 - 20 * math.sin(math.radians(a)))
        for a in (30, 150, 210, 330)
    ]
    for (gx, gy), (wx, wy) in zip(got, want):
        assert math.isclose(gx, wx, abs_tol=1e-9) and math.isclose(gy, wy, abs_tol=1e-9)


def test_radar_directions_per_heading():
    kin = Kinematics.of(CarParams())
    assert kin.radar_dirs[0] == (18, 21, 0, 3, 6)
    assert kin.radar_dirs[23] == (17, 20, 23, 2, 5)


@pytest.mark.parametrize("bad", [6, -1, 1.0, "1", True, None])
def test_bad_actions_are_rejected(bad):
    with pytest.raises(sim.ActionError):
        check_action(bad, STUDY_ACTIONS)


def test_car_params_are_validated():
    with pytest.raises(ValueError, match="min_speed"):
        CarParams(min_speed=12, start_speed=10)
    with pytest.raises(ValueError, match="turn_step"):
        CarParams(turn_step=7)


def test_heading_index_is_the_row_of_every_per_heading_table():
    import numpy as np

    params = CarParams()
    assert [params.heading_index(a) for a in (0, 15, 90, 345)] == [0, 1, 6, 23]
    assert params.heading_index(-15) == 23 and params.heading_index(360) == 0  # wraps
    assert heading_index(np.array([0, 30, 375]), 15).tolist() == [0, 2, 1]
    kin = Kinematics.of(params)
    car = Car(position=[100.0, 100.0], angle=90, speed=10)
    cx, cy = car.center
    row = kin.corner_offsets[6]  # row 6 is heading 90
    assert corners(car, kin, params.turn_step) == [(cx + ox, cy + oy) for ox, oy in row]
