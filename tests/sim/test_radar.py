import os

import numpy as np
import pygame
import pytest

import sim
from sim import batch_kernel, cache, radar, table_kernels
from sim.radar import (
    RadarTable,
    build_ray_lengths,
    cast_ray_reference,
    sweep_ray_lengths,
    table_key,
)


def test_ray_lengths_on_a_hand_made_wall():
    wall = np.zeros((50, 60), dtype=bool)
    wall[:, 40] = True  # a vertical wall at x = 40
    east = build_ray_lengths(wall, 0, 30)
    assert east[10, 20] == 20 and east[10, 39] == 1 and east[10, 40] == 0
    assert east[10, 5] == 30  # nothing within range
    west = build_ray_lengths(wall, 180, 30)
    assert west[10, 5] == 6  # x = -1 is off the map: a wall
    north = build_ray_lengths(wall, 90, 100)
    assert north[10, 20] == 11  # y = -1 is off the map


BUILDS = [
    False,
    pytest.param(
        True, marks=pytest.mark.skipif(not batch_kernel.AVAILABLE, reason="numba not installed")
    ),
]
"""The two edge builds: numpy, and the numba-compiled loop (when numba is installed)."""
EDGE_BUILDS = [False, True] if batch_kernel.AVAILABLE else [False]
"""The same, for a test that checks both against one reference."""


@pytest.mark.slow
def test_edge_build_equals_the_sweep_on_random_walls():
    """Every pixel, every direction: walls of random density touching the map's edges (so rays
    leave the map too), ranges shorter and longer than the map; the directions of one wall
    share their edges, as a table's build shares them. Both edge builds (``EDGE_BUILDS``)
    against one sweep per direction."""
    rng = np.random.default_rng(3)
    for _ in range(12):
        h, w = (int(v) for v in rng.integers(3, 70, 2))
        wall = rng.random((h, w)) < rng.uniform(0.01, 0.6)
        radar_range = int(rng.integers(1, 100))
        edges: dict[bool, radar.WallEdges] = {compiled: {} for compiled in EDGE_BUILDS}
        for k in range(24):
            expected = sweep_ray_lengths(wall, 15 * k, radar_range)
            for compiled in EDGE_BUILDS:
                got = build_ray_lengths(wall, 15 * k, radar_range, compiled, edges[compiled])
                assert np.array_equal(got, expected), (h, w, radar_range, k, compiled)


@pytest.mark.slow
def test_edge_build_equals_the_sweep_on_the_oval(oval):
    """Both edge builds against one sweep per direction (the sweep is the slow part)."""
    for k in range(24):
        expected = sweep_ray_lengths(oval.wall, 15 * k, 300)
        for compiled in EDGE_BUILDS:
            got = build_ray_lengths(oval.wall, 15 * k, 300, compiled)
            assert np.array_equal(got, expected), (k, compiled)


def test_table_equals_per_pixel_reference_at_random_poses(oval):
    surface = pygame.image.load(str(oval.image_path))
    table = RadarTable.for_track(oval.wall, cache=False)
    rng = np.random.default_rng(0)
    checked = 0
    while checked < 300:
        x, y = rng.uniform(0, oval.width), rng.uniform(0, oval.height)
        if oval.is_wall(x, y):
            continue
        angle = int(rng.integers(24)) * 15
        ref = cast_ray_reference(surface, oval.wall_color, x, y, angle, 300)
        assert table.read(x, y, angle) == ref, (x, y, angle)
        checked += 1


@pytest.fixture
def cache_in(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("NEATQ_CACHE_DIR", str(folder))
    monkeypatch.delenv("NEATQ_CACHE_MAX_MB", raising=False)
    radar._MEMORY.clear()
    yield folder
    radar._MEMORY.clear()


@pytest.mark.slow
def test_disk_cache_round_trip(oval, cache_in):
    built = RadarTable.for_track(oval.wall, cache=True)
    (path,) = cache_in.glob("radar-*.npz")
    assert path.stat().st_size < built.lengths.nbytes / 5  # compressed
    radar._MEMORY.clear()
    loaded = RadarTable.for_track(oval.wall, cache=True)
    assert loaded is not built and np.array_equal(loaded.lengths, built.lengths)
    # a corrupt cache file is rebuilt, not trusted
    path.write_bytes(b"garbage")
    radar._MEMORY.clear()
    rebuilt = RadarTable.for_track(oval.wall, cache=True)
    assert np.array_equal(rebuilt.lengths, built.lengths)
    radar._MEMORY.clear()
    reread = radar._load_cached(table_key(oval.wall, 15, 300), oval.wall, 15, 300)
    assert np.array_equal(reread.lengths, built.lengths)


def test_a_wrong_shape_cache_file_is_rebuilt_not_read(oval, cache_in):
    """A (24, 10, 10) table under the oval's key used to make every reading 0."""
    key = table_key(oval.wall, 15, 300)
    cache.save(key, {"lengths": np.zeros((24, 10, 10), np.uint16)})
    table = RadarTable.for_track(oval.wall, cache=True)
    assert table.lengths.shape == (24, oval.height, oval.width)
    assert np.array_equal(table.lengths[3], build_ray_lengths(oval.wall, 45, 300))
    radar._MEMORY.clear()  # and the file was replaced by the right one
    assert radar._load_cached(key, oval.wall, 15, 300).lengths.shape == table.lengths.shape


@pytest.mark.parametrize(
    "bad",
    [
        {"lengths": np.zeros((24, 320, 480), np.int16)},  # wrong dtype
        {"lengths": np.full((24, 320, 480), 301, np.uint16)},  # readings past the range
        {"lengths": np.zeros((24, 320, 480), np.uint16), "extra": np.zeros(1)},  # other format
    ],
)
def test_a_cache_file_of_another_kind_is_rebuilt(oval, cache_in, bad):
    key = table_key(oval.wall, 15, 300)
    cache.save(key, bad)
    assert radar._load_cached(key, oval.wall, 15, 300) is None
    table = RadarTable.for_track(oval.wall, cache=True)
    assert np.array_equal(table.lengths[0], build_ray_lengths(oval.wall, 0, 300))


def test_a_file_under_another_key_is_not_read(oval, cache_in):
    """The key is stored inside the file: a file copied or renamed to a key is not trusted."""
    other = np.zeros_like(oval.wall)
    RadarTable.for_track(other, cache=True)
    (path,) = cache_in.glob("radar-*.npz")
    path.rename(cache_in / f"{table_key(oval.wall, 15, 300)}.npz")
    assert radar._load_cached(table_key(oval.wall, 15, 300), oval.wall, 15, 300) is None


def test_the_cache_is_pruned_past_its_size_limit(oval, cache_in, monkeypatch):
    cache_in.mkdir(parents=True)
    for i in range(4):  # older entries, 1 MB each, oldest first
        old = cache_in / f"radar-old{i}.npz"
        old.write_bytes(b"x" * 1_000_000)
        os.utime(old, (1_000_000 + i, 1_000_000 + i))
    stranger = cache_in / "notes.txt"  # not the cache's own: never deleted
    stranger.write_bytes(b"y" * 3_000_000)
    monkeypatch.setenv("NEATQ_CACHE_MAX_MB", "2.5")
    RadarTable.for_track(oval.wall, cache=True)
    names = sorted(p.name for p in cache_in.iterdir())
    new = f"{table_key(oval.wall, 15, 300)}.npz"
    assert names == sorted([new, "notes.txt", "radar-old2.npz", "radar-old3.npz"])
    total = sum((cache_in / n).stat().st_size for n in names if n != "notes.txt")
    assert total <= 2.5 * 1024 * 1024


def test_a_read_refreshes_an_entry_so_it_is_pruned_last(tmp_path):
    for name in ("radar-a.npz", "radar-b.npz", "course-c.npz"):
        (tmp_path / name).write_bytes(b"x" * 1000)
    os.utime(tmp_path / "radar-a.npz", (10, 10))
    os.utime(tmp_path / "radar-b.npz", (20, 20))
    os.utime(tmp_path / "course-c.npz", (5, 5))
    deleted = cache.prune(tmp_path, 1500, keep="course-c.npz")
    assert [p.name for p in deleted] == ["radar-a.npz", "radar-b.npz"]
    assert cache.prune(tmp_path, 0) == [tmp_path / "course-c.npz"]


@pytest.mark.parametrize("value", ["abc", "-1", "nan"])
def test_a_bad_size_limit_is_a_clear_error(monkeypatch, value):
    monkeypatch.setenv("NEATQ_CACHE_MAX_MB", value)
    with pytest.raises(ValueError, match="NEATQ_CACHE_MAX_MB"):
        cache.max_bytes()


def test_the_size_limit_defaults_to_1_gb_and_reads_megabytes(monkeypatch):
    monkeypatch.delenv("NEATQ_CACHE_MAX_MB", raising=False)
    assert cache.max_bytes() == 1024**3
    monkeypatch.setenv("NEATQ_CACHE_MAX_MB", "10")
    assert cache.max_bytes() == 10 * 1024**2


def test_a_build_shows_a_progress_line_on_stderr(oval, cache_in, capsys):
    RadarTable.for_track(oval.wall, cache=True, label="oval")
    err = capsys.readouterr().err
    assert "building the radar table for oval" in err and "built the radar table" in err
    radar._MEMORY.clear()
    RadarTable.for_track(oval.wall, cache=True, label="oval")  # from the disk: nothing to say
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("name", sim.list_tracks())
@pytest.mark.slow
def test_bundled_map_radar_matches_reference(name):
    """On every bundled map the fast radar reads exactly what the get_at loop reads."""
    track = sim.load_track(name)
    surface = pygame.image.load(str(track.image_path))
    table = RadarTable.for_track(track.wall)
    rng = np.random.default_rng(1)
    road = np.argwhere(~track.wall)
    for i in rng.choice(len(road), size=150, replace=False):
        y, x = road[i]
        px, py = x + rng.random(), y + rng.random()
        angle = int(rng.integers(24)) * 15
        ref = cast_ray_reference(surface, track.wall_color, px, py, angle, 300)
        assert table.read(px, py, angle) == ref, (name, px, py, angle)


@pytest.mark.parametrize("numba_on", BUILDS)
def test_the_default_keeps_the_table_on_disk_only_for_the_numpy_build(
    oval, cache_in, monkeypatch, numba_on
):
    """With numba the table is rebuilt (cheaper than zlib and a read back): no file; with
    numpy only it is written, and read back equal."""
    monkeypatch.setattr(table_kernels, "AVAILABLE", numba_on)
    assert radar.disk_cached() is (not numba_on)
    built = RadarTable.for_track(oval.wall)
    assert len(list(cache_in.glob("radar-*.npz"))) == (0 if numba_on else 1)
    radar._MEMORY.clear()
    again = RadarTable.for_track(oval.wall)
    assert again is not built and np.array_equal(again.lengths, built.lengths)
