"""Direction-aware laps and signed progress (``sim.laps``, ``sim.centreline``)."""

import math

import numpy as np
import pytest

import sim
from sim.baselines import follow_walls
from sim.centreline import arc_length_map, centre_line, lap_length, wrapped_delta
from sim.course import Course
from sim.track import Checkpoint, Pose, Track


def drive(env, policy, steps, **reset):
    obs, info = env.reset(**reset)
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(int(policy(obs)[0]))
        if terminated or truncated:
            break
    return info


@pytest.mark.slow
def test_wall_follower_started_backwards_never_scores_a_lap_or_checkpoint():
    track = sim.load_track("map1_loop")
    s = track.start
    env = sim.RaceEnv(track, max_steps=2000)
    info = drive(env, follow_walls, 2000, options={"pose": (s.x, s.y, (s.angle + 180) % 360)})
    assert not info["crashed"] and info["steps"] == 2000  # it drove the whole time...
    assert info["laps"] == 0 and info["checkpoints"] == 0  # ...and earned nothing
    assert info["progress"] < -3 * Course.build(track).lap_length  # three laps the wrong way


@pytest.mark.slow
def test_forward_laps_count_and_progress_adds_up_to_the_lap_length():
    track = sim.load_track("map1_loop")
    env = sim.RaceEnv(track, max_steps=4000, max_laps=2)
    info = drive(env, follow_walls, 4000)
    length = env.course.lap_length
    assert info["laps"] == 2 and info["finished"] and not info["crashed"]
    assert len(info["lap_times"]) == 2 and info["lap_time"] == info["lap_times"][-1]
    assert sum(info["lap_times"]) <= info["steps"]
    # two laps from a start 40 px past the line, ending just over the line
    assert abs(info["progress"] - 2 * length) < 60
    assert info["lap_progress"] < 60 and info["lap_steps"] == 0


def test_max_laps_ends_the_episode_as_terminated_not_crashed(oval):
    env = sim.RaceEnv(oval, max_steps=3000, max_laps=1)
    obs, info = env.reset()
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(int(follow_walls(obs)[0]))
    assert terminated and info["finished"] and not info["crashed"] and info["laps"] == 1
    with pytest.raises(RuntimeError, match="finished"):
        env.step(0)


def test_crossing_the_line_backwards_after_all_checkpoints_is_no_lap(oval):
    """Collect every checkpoint forwards, then reverse over the finish line: nothing."""
    env = sim.RaceEnv(oval, max_steps=3000)
    env.reset()
    env.next_checkpoint = len(oval.checkpoints)  # as if all were collected
    course = env.course
    (px, py), (qx, qy) = course.finish
    mx, my = (px + qx) / 2, (py + qy) / 2
    # a path that crosses the line against the lap's direction
    ahead = course.centre[3] - course.centre[0]
    ahead = ahead / np.hypot(*ahead)
    a = (mx + 5 * ahead[0], my + 5 * ahead[1])
    b = (mx - 5 * ahead[0], my - 5 * ahead[1])
    assert not sim.laps.crosses_forwards(*a, *b, *course.finish)
    assert sim.laps.crosses_forwards(*b, *a, *course.finish)


def test_a_checkpoint_entered_before_driving_forwards_to_it_does_not_count(oval):
    env = sim.RaceEnv(oval)
    env.reset()
    cp = oval.checkpoints[0]
    env.lap_progress = -1000.0  # as if it had come from behind the start, driving backwards
    env._advance(env.car.center, (cp.x, cp.y), crashed=False)
    assert env.checkpoints == 0
    env.lap_progress = env.course.checkpoint_arc[0]  # forwards, just far enough
    env._advance(env.car.center, (cp.x, cp.y), crashed=False)
    assert env.checkpoints == 1


def open_square_track(size=600):
    """A square of open road (walls round the border) with a centre line round it."""
    wall = np.zeros((size, size), dtype=bool)
    wall[:30, :] = wall[-30:, :] = wall[:, :30] = wall[:, -30:] = True
    c = size / 2
    r = size / 2 - 120
    ring = [(c + r * math.cos(t), c - r * math.sin(t)) for t in np.linspace(0, 2 * math.pi, 64)]
    return Track(
        name="square",
        image_path=None,
        json_path=None,
        wall=wall,
        start=Pose(c + r, c, 90),
        checkpoints=(Checkpoint(c, c - r, 60.0), Checkpoint(c - r, c, 60.0)),
        finish_line=((c + r - 80, c + 10), (c + r + 80, c + 10)),
        wall_color=(255, 255, 255),
        aspects={},
        centre_line=tuple(ring[:-1]),
    )


def test_circling_in_place_earns_no_progress():
    track = open_square_track()
    env = sim.RaceEnv(track, max_steps=400)
    s = track.start
    obs, info = env.reset(options={"pose": (s.x, s.y, 0)})  # on the centre line
    worst = 0.0
    for _ in range(400):  # turn left at minimum speed: a circle of about 38 px radius
        obs, _, terminated, truncated, info = env.step(1)
        assert not terminated
        worst = max(worst, abs(info["progress"]))
    assert info["distance"] > 3000 and worst < 250 and info["checkpoints"] == 0


def test_wrapped_delta_is_small_across_the_finish_line():
    assert wrapped_delta(995.0, 5.0, 1000.0) == pytest.approx(10.0)
    assert wrapped_delta(5.0, 995.0, 1000.0) == pytest.approx(-10.0)
    assert wrapped_delta(np.array([100.0]), np.array([90.0]), 1000.0)[0] == pytest.approx(-10)


@pytest.mark.slow
def test_arc_length_map_matches_nearest_centre_line_point():
    track = sim.load_track("map2_curves")
    line = centre_line(track)
    arc = arc_length_map(line, track.width, track.height, 100.0)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
    rng = np.random.default_rng(0)
    ys, xs = np.nonzero(np.isfinite(arc))
    for i in rng.choice(len(xs), 200, replace=False):
        d = np.hypot(line[:, 0] - xs[i] - 0.5, line[:, 1] - ys[i] - 0.5)
        assert arc[ys[i], xs[i]] == pytest.approx(s[np.argmin(d)], abs=1e-3)
    assert lap_length(line) == pytest.approx(s[-1] + np.hypot(*(line[-1] - line[0])))
