"""``study.evaluate``: test start poses and test episodes."""

import numpy as np
import pytest

import sim
from study.agents import Agent
from study.evaluate import jittered_poses, run_episodes
from study.measures import summarize


@pytest.fixture(scope="module")
def envs_of_every_map():
    return {name: sim.RaceEnv(sim.load_track(name), max_steps=50) for name in sim.list_tracks()}


@pytest.mark.parametrize("jitter", [10.0, 60.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.slow
def test_poses_start_at_the_tracks_start_and_never_on_a_wall(envs_of_every_map, jitter, seed):
    for name, env in envs_of_every_map.items():
        poses = jittered_poses(env.course, 25, jitter, seed)
        s = env.track.start
        assert len(poses) == 25
        assert poses[0] == (s.x, s.y, s.angle)
        for x, y, angle in poses:
            assert abs(x - s.x) <= jitter and abs(y - s.y) <= jitter
            assert angle % env.params.turn_step == 0
            _, info = env.reset(options={"pose": (x, y, angle)})
            assert not info["crashed"], (name, x, y, angle)


@pytest.mark.slow
def test_jitter_rejects_wall_poses_rather_than_shrinking(envs_of_every_map):
    """With 60 px jitter on a ~140 px road many draws hit a wall; the poses still spread out."""
    env = envs_of_every_map["map1_loop"]
    poses = jittered_poses(env.course, 40, 60.0, 0)
    assert max(abs(x - env.track.start.x) for x, _, _ in poses) > 30


def test_same_seed_same_poses_and_zero_jitter_repeats_the_start(envs_of_every_map):
    env = envs_of_every_map["map2_curves"]
    assert jittered_poses(env.course, 10, 10.0, 5) == jittered_poses(env.course, 10, 10.0, 5)
    assert jittered_poses(env.course, 10, 10.0, 5) != jittered_poses(env.course, 10, 10.0, 6)
    assert set(jittered_poses(env.course, 4, 0.0, 5)) == {jittered_poses(env.course, 1, 0.0, 5)[0]}


@pytest.mark.parametrize("name", ["map1_loop", "map2_curves"])
def test_large_jitter_keeps_poses_on_the_map(envs_of_every_map, name):
    env = envs_of_every_map[name]
    height, width = env.track.wall.shape
    poses = jittered_poses(env.course, 30, 200.0, 0)
    assert all(0 <= x < width and 0 <= y < height for x, y, _ in poses)


@pytest.mark.slow
def test_run_episodes_drives_each_pose_with_the_agent_as_race_env_would():
    track = sim.load_track("map1_loop")
    up = Agent("test", None, lambda obs: np.zeros(len(obs), dtype=np.int64))  # always speed up
    results = run_episodes(up, track, 3, limit=40, jitter=10.0, seed=1)
    assert len(results) == 3
    assert all(r.steps <= 40 for r in results)
    summary = summarize(results)
    assert summary["episodes"] == 3
    assert summary["crash_rate"] == sum(r.crashed for r in results) / 3
    assert summary["mean_distance"] == pytest.approx(sum(r.distance for r in results) / 3)
    for r in results:  # each episode is the drive RaceEnv gives from that pose
        env = sim.RaceEnv(track, max_steps=40, max_laps=3)
        env.reset(options={"pose": r.pose})
        terminated = truncated = False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(0)
        assert (info["steps"], info["distance"], info["crashed"]) == (r.steps, r.distance,
                                                                      r.crashed)  # fmt: skip
        assert info["progress"] == r.progress


def test_zero_episodes_drive_none(envs_of_every_map):
    assert jittered_poses(envs_of_every_map["map1_loop"].course, 0, 10.0, 0) == []
