import math

import numpy as np

from sim.car import Car, CarParams, Kinematics, corners
from sim.footprint import CLEAR, body_mask, build_clearance_table, build_crash_table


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


def clearance_by_sweep(wall, kin, size, reach):
    """The clearance table written as the plain sweep: for each heading, every length from
    ``reach`` down to 0 stamps the pixels whose sample at that length is on the body mask."""
    h, w = wall.shape
    table = np.full((len(kin.dirs), h, w), CLEAR, dtype=np.uint8)
    pad = reach + 2
    for k, (dx, dy) in enumerate(kin.dirs):
        padded = np.ones((h + 2 * pad, w + 2 * pad), dtype=bool)
        padded[pad : pad + h, pad : pad + w] = body_mask(wall, kin, k, size)
        for L in range(reach, -1, -1):
            ox, oy = math.floor(L * dx), math.floor(L * dy)
            np.copyto(table[k], L, where=padded[pad + oy : pad + oy + h, pad + ox : pad + ox + w])
    return table


def test_clearance_table_equals_the_plain_sweep_on_random_walls():
    rng = np.random.default_rng(8)
    params = CarParams()
    kin = Kinematics.of(params)
    for density in (0.002, 0.02, 0.2):
        wall = rng.random((70, 90)) < density
        expected = clearance_by_sweep(wall, kin, params.size, 21)
        assert np.array_equal(build_clearance_table(wall, kin, params.size, 21), expected)
