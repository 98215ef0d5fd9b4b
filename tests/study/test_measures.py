"""``study.measures``: the L-lap task's success, lap time, progress and score."""

import pytest

import sim
from sim.course import Course
from study.agents import wall_follower_agent
from study.evaluate import run_episodes
from study.measures import episode_result, summarize, time_limit


@pytest.fixture(scope="module")
def course():
    return Course.build(sim.load_track("map1_loop"))


def info(**kw):
    base = {"laps": 0, "crashed": False, "checkpoints": 0, "steps": 100, "distance": 1000.0,
            "progress": 0.0, "lap_times": []}  # fmt: skip
    return {**base, **kw}


def test_a_finished_drive_scores_the_ceilings_time_over_its_own(course):
    ceiling = course.ceiling_steps(3)
    done = info(laps=3, steps=round(2 * ceiling), progress=3 * course.lap_length,
                lap_times=[1, 2, 3])  # fmt: skip
    r = episode_result(done, course, 3, time_limit(course, 3))
    assert r.success and r.progress_fraction == pytest.approx(1.0)
    assert r.score == pytest.approx(ceiling / round(2 * ceiling))
    assert r.lap_time == 2


def test_a_crash_is_charged_the_whole_time_limit(course):
    limit = time_limit(course, 3)
    fast_crash = info(crashed=True, steps=10, progress=200.0)
    r = episode_result(fast_crash, course, 3, limit)
    assert not r.success and r.score == pytest.approx(200.0 / (20 * limit))
    assert r.score < 0.05  # ten fast steps then a crash is worth almost nothing


def test_driving_backwards_scores_below_zero(course):
    r = episode_result(info(steps=500, progress=-4000.0), course, 3, time_limit(course, 3))
    assert r.score < 0 and r.progress_fraction < 0


def test_the_wall_follower_laps_map1_but_stays_below_the_ceiling():
    track = sim.load_track("map1_loop")
    results = run_episodes(wall_follower_agent(), track, 4, jitter=10.0, seed=0)
    summary = summarize(results)
    assert summary["success_rate"] == 1.0
    assert 0.3 < summary["mean_score"] < 1.02  # an easy loop: close to the ceiling
    assert all(len(r.lap_times) == 3 for r in results)
    assert summary["mean_lap_time"] > 0.95 * Course.build(track).ceiling_steps(1)


def test_time_limit_is_three_ceiling_times(course):
    assert time_limit(course, 2) == pytest.approx(3 * 2 * course.lap_length / 20, abs=1)
