import numpy as np
import pygame
import pytest

import sim
from sim.radar import RadarTable, build_ray_lengths, cast_ray_reference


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


def test_disk_cache_round_trip(oval, tmp_path, monkeypatch):
    monkeypatch.setenv("NEATQ_CACHE_DIR", str(tmp_path / "cache"))
    from sim import radar

    radar._MEMORY.clear()
    built = RadarTable.for_track(oval.wall)
    assert list((tmp_path / "cache").glob("radar-*.npy"))
    radar._MEMORY.clear()
    loaded = RadarTable.for_track(oval.wall)
    assert loaded is not built and np.array_equal(loaded.lengths, built.lengths)
    # a corrupt cache file is rebuilt, not trusted
    for f in (tmp_path / "cache").glob("radar-*.npy"):
        f.write_bytes(b"garbage")
    radar._MEMORY.clear()
    rebuilt = RadarTable.for_track(oval.wall)
    assert np.array_equal(rebuilt.lengths, built.lengths)


@pytest.mark.parametrize("name", sim.list_tracks())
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
