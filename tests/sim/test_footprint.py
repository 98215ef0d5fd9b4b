import numpy as np

from sim.car import Car, CarParams, Kinematics, corners
from sim.footprint import build_crash_table


def test_crash_table_equals_four_corner_test_from_pixel_centre(oval):
    params = CarParams()
    kin = Kinematics.of(params)
    table = build_crash_table(oval.wall, kin)
    rng = np.random.default_rng(0)
    crashes = 0
    for _ in range(2000):
        x, y = int(rng.integers(oval.width)), int(rng.integers(oval.height))
        k = int(rng.integers(params.n_headings))
        car = Car.at(x + 0.5, y + 0.5, k * params.turn_step, params)
        expected = any(oval.is_wall(cx, cy) for cx, cy in corners(car, kin, params.turn_step))
        assert table[k, y, x] == expected, (x, y, k)
        crashes += expected
    assert 0 < crashes < 2000


def test_crash_table_near_map_edge_counts_off_map_as_wall():
    wall = np.zeros((100, 100), dtype=bool)
    table = build_crash_table(wall, Kinematics.of(CarParams()))
    assert not table[:, 50, 50].any()
    assert table[0, 50, 2] and table[0, 2, 50]  # corners reach off the map
