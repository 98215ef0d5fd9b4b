"""The compiled table builders (sim.table_kernels) against the numpy references, bit for bit,
on a bundled map: the radar table, the swept clearance table and the arc-length map."""

import numpy as np
import pytest

import sim
from sim import batch_kernel, centreline, footprint, radar, table_kernels
from sim.car import CarParams, Kinematics

pytestmark = pytest.mark.skipif(not batch_kernel.AVAILABLE, reason="numba not installed")


@pytest.fixture(scope="module")
def narrow():
    return sim.load_track("map5_narrow")


@pytest.mark.slow
def test_compiled_radar_table_equals_numpy(narrow):
    """All 24 directions, sharing their edges as RadarTable.build does, and the table
    RadarTable.build fills plane by plane."""
    shared: radar.WallEdges = {}
    planes = []
    for k in range(24):
        want = radar.build_ray_lengths(narrow.wall, 15 * k, 300, compiled=False)
        got = radar.build_ray_lengths(narrow.wall, 15 * k, 300, compiled=True, edges=shared)
        assert got.dtype == want.dtype and np.array_equal(got, want), k
        planes.append(want)
    assert len(shared) == 8  # the unit steps, each found once for all directions
    assert np.array_equal(radar.RadarTable.build(narrow.wall).lengths, np.stack(planes))


@pytest.mark.slow
def test_compiled_clearance_table_equals_numpy(narrow):
    """The whole swept table (body masks and first hits), and the body masks alone: every
    heading's mask is a real dilation (more wall than the map, not all of it)."""
    params = CarParams()
    kin = Kinematics.of(params)
    reach = params.max_speed + 1
    tables = {
        compiled: footprint.build_clearance_table(narrow.wall, kin, params.size, reach, compiled)
        for compiled in (False, True)
    }
    assert np.array_equal(tables[True], tables[False])
    assert (tables[False] == 0).any() and (tables[False] == footprint.CLEAR).any()
    for k in range(0, 24, 5):
        want = footprint.body_mask(narrow.wall, kin, k, params.size, compiled=False)
        got = footprint.body_mask(narrow.wall, kin, k, params.size, compiled=True)
        assert np.array_equal(got, want), k
        assert narrow.wall.sum() < want.sum() < want.size


def test_compiled_shifted_or_equals_numpy_on_random_masks():
    """Offsets of both signs up to the pad, masks touching the map's edges."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        mask = rng.random((h, w)) < rng.uniform(0.0, 0.3)
        pad = int(rng.integers(1, 8))
        offsets = [tuple(int(v) for v in rng.integers(-pad, pad + 1, 2)) for _ in range(6)]
        want = footprint._shifted_or(mask, offsets, pad, compiled=False)
        got = footprint._shifted_or(mask, offsets, pad, compiled=True)
        assert got.dtype == bool and np.array_equal(got, want)


@pytest.mark.slow
def test_compiled_arc_length_map_equals_numpy(narrow):
    line = centreline.centre_line(narrow)
    want = centreline.arc_length_map(line, narrow.width, narrow.height, 100.0, compiled=False)
    got = centreline.arc_length_map(line, narrow.width, narrow.height, 100.0, compiled=True)
    assert got.dtype == want.dtype == np.float32
    assert np.array_equal(got, want, equal_nan=True)
    assert np.isnan(want).any() and (~np.isnan(want)).sum() > 100_000  # a band, not the map


def test_compiled_builds_need_numba(monkeypatch):
    monkeypatch.setattr(table_kernels, "AVAILABLE", False)
    wall = np.zeros((8, 8), dtype=bool)
    with pytest.raises(ImportError, match="numba"):
        radar.build_ray_lengths(wall, 0, 5, compiled=True)
    with pytest.raises(ImportError, match="numba"):
        footprint._shifted_or(wall, [(0, 0)], 1, compiled=True)
    with pytest.raises(ImportError, match="numba"):
        centreline.arc_length_map(np.array([[1.0, 1.0], [5.0, 5.0], [1.0, 5.0]]), 8, 8, 3.0, True)
    assert radar.build_ray_lengths(wall, 0, 5)[0, 0] == 5  # numpy, by default without numba


@pytest.mark.slow
def test_compiled_first_hits_into_a_strided_plane(narrow):
    """A plane that is not contiguous (every other column of a wider array) gets the same
    lengths as a contiguous one."""
    wall = narrow.wall[:200, :300]
    ray = radar.ray_offsets(30, 120)
    want = radar.first_hits(wall, ray, compiled=False)
    wide = np.zeros((200, 600), dtype=np.uint16)
    radar.first_hits_into(wide[:, ::2], wall, ray, compiled=True)
    assert np.array_equal(wide[:, ::2], want) and not wide[:, 1::2].any()
