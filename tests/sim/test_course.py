"""The course's tables: the fast arc-length fill against its straightforward form, and the
disk cache of the clearance and arc-length tables."""

import numpy as np
import pytest

import sim
from sim import cache, course, radar
from sim.car import CarParams
from sim.centreline import arc_length_map, centre_line, fill_unmapped
from sim.course import Course


def fill_by_whole_map_rolls(arc, wall, max_rounds=2000):
    """The rule of ``fill_unmapped`` written over the whole map: rounds of four passes (from
    above, below, left, right), each shifting the map by one pixel (the first, slow form)."""
    road = ~wall
    for _ in range(max_rounds):
        todo = np.isnan(arc) & road
        if not todo.any():
            break
        changed = False
        for axis, shift in ((0, 1), (0, -1), (1, 1), (1, -1)):
            src = np.roll(arc, shift, axis=axis)
            edge = 0 if shift == 1 else -1
            (src[edge, :] if axis == 0 else src[:, edge]).fill(np.nan)
            take = todo & ~np.isnan(src)
            if take.any():
                arc[take] = src[take]
                todo &= ~take
                changed = True
        if not changed:
            break
    return arc


@pytest.mark.slow
def test_fill_equals_the_whole_map_rule_on_random_maps():
    rng = np.random.default_rng(5)
    for _ in range(200):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        wall = rng.random((h, w)) < rng.uniform(0.0, 0.6)
        mapped = rng.random((h, w)) < rng.uniform(0.0, 0.2)
        arc = np.where(mapped, rng.random((h, w)) * 100, np.nan).astype(np.float32)
        rounds = int(rng.integers(1, 30))
        expected = fill_by_whole_map_rolls(arc.copy(), wall, rounds)
        assert np.array_equal(fill_unmapped(arc.copy(), wall, rounds), expected, equal_nan=True)


def test_fill_reaches_a_wide_open_area_and_not_a_walled_off_one():
    wall = np.zeros((30, 60), dtype=bool)
    wall[:, 40] = True  # columns 41.. are cut off from the mapped pixel
    arc = np.full((30, 60), np.nan, dtype=np.float32)
    arc[0, 0] = 7.0
    fill_unmapped(arc, wall)
    assert (arc[:, :40] == 7.0).all() and np.isnan(arc[:, 40:]).all()


@pytest.fixture
def cache_in(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("NEATQ_CACHE_DIR", str(folder))
    monkeypatch.delenv("NEATQ_CACHE_MAX_MB", raising=False)
    course._CACHE.clear()
    radar._MEMORY.clear()
    yield folder
    course._CACHE.clear()
    radar._MEMORY.clear()


@pytest.mark.slow
def test_course_tables_come_back_from_the_disk_cache(oval, cache_in):
    built = Course.build(oval)
    assert len(list(cache_in.glob("course-*.npz"))) == 1
    course._CACHE.clear()
    loaded = Course.build(oval)
    assert loaded is not built
    assert np.array_equal(loaded.clearance, built.clearance)
    assert np.array_equal(loaded.arc, built.arc, equal_nan=True)
    other = Course.build(oval, CarParams(crash_test="corners"))  # other params, other entry
    assert len(list(cache_in.glob("course-*.npz"))) == 2
    assert not np.array_equal(other.clearance, built.clearance)


@pytest.mark.slow
def test_a_wrong_shape_course_file_is_rebuilt(oval, cache_in):
    built = Course.build(oval)
    (path,) = cache_in.glob("course-*.npz")
    key = path.stem
    cache.save(key, {"clearance": np.zeros((24, 10, 10), np.uint8),
                     "arc": np.zeros((10, 10), np.float32)})  # fmt: skip
    course._CACHE.clear()
    rebuilt = Course.build(oval)
    assert rebuilt.clearance.shape == built.clearance.shape
    assert np.array_equal(rebuilt.clearance, built.clearance)


@pytest.mark.slow
def test_every_road_pixel_of_the_oval_gets_an_arc_length(oval, cache_in):
    """The oval's ring is wider than ARC_REACH in places, so the fill has work to do there."""
    near = arc_length_map(centre_line(oval), oval.width, oval.height, course.ARC_REACH)
    assert np.isnan(near[~oval.wall]).any()
    for _ in range(2):  # built, then from the cache
        assert not np.isnan(Course.build(oval).arc[~oval.wall]).any()
        course._CACHE.clear()


@pytest.mark.parametrize("jobs", [1, 2])
@pytest.mark.slow
def test_warm_tables_fills_the_disk_cache_for_later_builds(
    tmp_path, track_writer, cache_in, capsys, jobs
):
    """Two tracks, in this process or in two spawned workers: each gets its course file, and
    a later build reads it (it says nothing about building its crash and progress tables)
    and equals a build without the cache."""
    paths = [
        track_writer(tmp_path, "oval"),
        track_writer(tmp_path, "island", inner=(130, 135, 220, 50)),
    ]
    course.warm_tables([str(p) for p in paths], jobs=jobs)
    assert len(list(cache_in.glob("course-*.npz"))) == 2
    assert len(list(cache_in.glob("radar-*.npz"))) == (2 if radar.disk_cached() else 0)
    capsys.readouterr()
    for path in paths:
        track = sim.load_track(path)
        warm = Course.build(track)
        assert "crash and progress tables" not in capsys.readouterr().err
        cold = course.course_tables(track, CarParams(), warm.kinematics, warm.centre)
        assert np.array_equal(warm.clearance, cold[0])


def test_warm_tables_builds_nothing_with_the_cache_off(oval_path, monkeypatch, capsys):
    monkeypatch.setenv("NEATQ_CACHE_DIR", "off")
    course.warm_tables([str(oval_path)], jobs=2)
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_warm_tables_raises_a_worker_error(tmp_path, oval_path, cache_in, monkeypatch):
    """A track that fails to load stops the warming: found in this process (``is_warm``
    loads each track), or, past that check, raised from the worker that builds it. The other
    worker builds the small oval: any valid track will do beside the missing one (a bundled
    map's tables take seconds to build)."""
    tracks = [str(tmp_path / "missing.json"), str(oval_path)]
    with pytest.raises(sim.TrackError):
        course.warm_tables(tracks, jobs=2)
    monkeypatch.setattr(course, "is_warm", lambda name, params=None: False)
    with pytest.raises(sim.TrackError):
        course.warm_tables(tracks, jobs=2)


@pytest.mark.slow
def test_the_course_cache_keeps_the_recently_used_courses_within_its_size(
    oval, cache_in, monkeypatch
):
    """Least recently used out: a comparison that tests every run on each of its tracks in
    turn finds them all in the cache when they fit (a first-in-first-out cache evicted each
    one just before it was needed again)."""
    params = [CarParams(max_speed=m) for m in (18, 20, 22)]
    size = course.course_bytes(Course.build(oval, params[0]))
    course._CACHE.clear()
    monkeypatch.setenv(course.CACHE_MB_VARIABLE, str(3.5 * size / 2**20))  # room for three
    built = [Course.build(oval, p) for p in params]
    for _ in range(2):  # cycling through three tracks: every build is a hit
        assert [Course.build(oval, p) for p in params] == built
    monkeypatch.setenv(course.CACHE_MB_VARIABLE, str(2.5 * size / 2**20))  # room for two
    Course.build(oval, params[1])  # params[0] is now the least recently used
    Course.build(oval, CarParams(max_speed=24))
    assert Course.build(oval, params[1]) is built[1]
    assert Course.build(oval, params[2]) is not built[2]  # evicted with params[0]
    assert len(course._CACHE) == 2


@pytest.mark.parametrize("value", ["lots", "-5", "nan"])
@pytest.mark.slow
def test_a_bad_course_cache_size_is_refused_naming_the_variable(oval, cache_in, monkeypatch, value):
    monkeypatch.setenv(course.CACHE_MB_VARIABLE, value)
    with pytest.raises(ValueError, match="NEATQ_COURSE_CACHE_MB"):
        Course.build(oval)


@pytest.mark.slow
def test_warm_tables_starts_no_worker_for_tracks_the_cache_holds(
    tmp_path, track_writer, cache_in, monkeypatch
):
    """A comparison warms its tracks' tables before its workers start; when the cache holds
    them all, no process is spawned to find that out. A track whose course file is gone is
    warm no longer, and only it is built again."""
    paths = [str(track_writer(tmp_path, "oval")),
             str(track_writer(tmp_path, "island", inner=(130, 135, 220, 50)))]  # fmt: skip
    course.warm_tables(paths, jobs=1)
    assert all(course.is_warm(p) for p in paths)

    def no_pool(*args, **kwargs):
        raise AssertionError("warm_tables started worker processes")

    monkeypatch.setattr(course, "ProcessPoolExecutor", no_pool)
    course.warm_tables(paths, jobs=2)
    files = sorted(cache_in.glob("course-*.npz"))
    track = sim.load_track(paths[1])
    gone = cache_in / f"{course.course_key(track, CarParams(), centre_line(track))}.npz"
    assert gone in files
    gone.unlink()
    assert course.is_warm(paths[0]) and not course.is_warm(paths[1])
    course.warm_tables(paths, jobs=2)  # one track to build: in this process, no pool
    assert sorted(cache_in.glob("course-*.npz")) == files
