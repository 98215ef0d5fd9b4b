import numpy as np
import pytest

import sim
from sim.actions import THREE_ACTIONS
from sim.baselines import follow_walls
from sim.rewards import study_reward, tutorial_copy_reward


def drive(env, steps, policy=follow_walls, seed=None):
    obs, info = env.reset(seed=seed)
    rewards, infos = [], [info]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(int(policy(obs)[0]))
        rewards.append(r)
        infos.append(info)
        if term or trunc:
            break
    return rewards, infos, term, trunc


def test_reset_returns_radars_and_info(oval):
    env = sim.RaceEnv(oval)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (5,)
    assert env.observation_space.contains(obs)
    # from (240, 230) heading east: the outer edge (row 280) is 50 px to the right (down), the
    # island (rows 140..179) 51 px to the left (up)
    assert obs[0] == 50 and obs[4] == 51 and obs[2] == 197
    for key in ("distance", "speed", "checkpoints", "laps", "steps"):
        assert key in info
    assert info["speed"] == 10 and info["laps"] == 0


def test_laps_count_only_after_checkpoints_in_order(oval):
    env = sim.RaceEnv(oval)
    rewards, infos, term, trunc = drive(env, 400)
    assert not term
    lap_steps = [i for i, r in enumerate(rewards) if r == 50.0]
    cp_steps = [i for i, r in enumerate(rewards) if r == 10.0]
    assert len(lap_steps) >= 2
    assert len(cp_steps) == 3 * len(lap_steps) + infos[-1]["next_checkpoint"]
    # exactly three checkpoint rewards between consecutive laps
    for a, b in zip(lap_steps, lap_steps[1:]):
        assert sum(a < c < b for c in cp_steps) == 3
    assert infos[-1]["laps"] == len(lap_steps)
    assert infos[-1]["checkpoints"] == len(cp_steps)


def test_crossing_the_finish_line_backwards_or_early_gives_nothing(oval):
    env = sim.RaceEnv(oval)
    # start just before the finish line, heading east: crossing it before any checkpoint
    env.reset(options={"pose": (185, 230, 0)})
    _, r, *_ = env.step(0)
    _, r2, *_ = env.step(0)
    assert (r, r2) == (0.0, 0.0) and env.laps == 0


def test_crash_ends_episode_with_study_penalty(oval):
    env = sim.RaceEnv(oval)
    env.reset()
    total_distance = 0
    for _ in range(100):
        obs, r, term, trunc, info = env.step(0)  # full speed straight into the wall
        if term:
            break
    assert term and not trunc and info["crashed"]
    assert r == pytest.approx(-1000 + info["distance"] / 10)
    total_distance = info["distance"]
    assert total_distance == sum([12, 14, 16, 18, 20] + [20] * (info["steps"] - 5))
    with pytest.raises(RuntimeError, match="crashed"):
        env.step(0)


def test_truncated_at_max_steps(oval):
    env = sim.RaceEnv(oval, max_steps=50)
    rewards, infos, term, trunc = drive(env, 1000)
    assert trunc and not term and infos[-1]["steps"] == 50


def test_same_seed_same_run(oval):
    env = sim.RaceEnv(oval)
    a = drive(env, 200, seed=7)
    b = drive(env, 200, seed=7)
    assert a[0] == b[0] and [i["x"] for i in a[1]] == [i["x"] for i in b[1]]
    env.reset(seed=5)
    s1 = [env.action_space.sample() for _ in range(5)]
    env.reset(seed=5)
    assert s1 == [env.action_space.sample() for _ in range(5)]


@pytest.mark.parametrize("seed", [1.5, "3", -1, True])
def test_non_integer_seed_is_rejected(oval, seed):
    with pytest.raises(TypeError, match="seed"):
        sim.RaceEnv(oval).reset(seed=seed)


def test_action_outside_set_is_rejected(oval):
    env = sim.RaceEnv(oval, actions=THREE_ACTIONS)
    env.reset()
    with pytest.raises(sim.ActionError, match="outside the action set"):
        env.step(3)
    env.step(np.int64(1))  # numpy ints are fine


def test_a_pure_turn_in_place_covers_no_distance(oval):
    """``"study_in_place"``: the study's pure turn changes the heading and keeps the car (and
    its speed) where it is; the turns that speed up still move."""
    moving, still = sim.RaceEnv(oval), sim.RaceEnv(oval, actions=sim.ACTION_SETS["study_in_place"])
    moving.reset(), still.reset()
    start = still.car.center
    moving.step(1), still.step(1)  # turn left
    assert still.car.center == start and still.car.distance == 0.0
    assert still.car.angle == moving.car.angle and still.car.speed == moving.car.speed
    assert moving.car.center != start and moving.car.distance == moving.car.speed
    still.step(4)  # turn left and speed up: moves
    assert still.car.center != start and still.car.distance == still.car.speed == 12
    assert [a.moves for a in still.actions] == [True, False, False, True, True, True]
    assert sim.ACTION_SETS["three_in_place"][1] == sim.THREE_ACTIONS[1]  # straight moves


def test_reward_functions():
    assert study_reward(1, 0, False, 123.0) == 10.0
    assert study_reward(1, 1, False, 123.0) == 60.0
    assert study_reward(0, 0, True, 500.0) == -950.0
    assert tutorial_copy_reward(1, 0, False, 500.0) == 50.0
    assert tutorial_copy_reward(0, 1, False, 500.0) == 50.0


def test_custom_reward_callable(oval):
    env = sim.RaceEnv(oval, reward=lambda cp, lap, crashed, d: 1.0)
    env.reset()
    assert env.step(0)[1] == 1.0
    with pytest.raises(ValueError, match="unknown reward"):
        sim.RaceEnv(oval, reward="nope")


def test_bad_render_mode(oval):
    with pytest.raises(ValueError, match="render_mode"):
        sim.RaceEnv(oval, render_mode="fullscreen")


def test_gymnasium_check_env(oval):
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    env = sim.make_gym_env(oval, render_mode="rgb_array")
    assert isinstance(env, gym.Env)
    check_env(env)
    obs, _ = env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (oval.height, oval.width, 3) and frame.dtype == np.uint8


def test_registered_env_through_gymnasium_make(oval_path):
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    env_id = sim.register_gym_env()
    assert sim.register_gym_env() == env_id  # registering twice is harmless
    env = gym.make(env_id, track=str(oval_path), render_mode="rgb_array")
    check_env(env.unwrapped)  # with a spec, the render-mode checks run too
    obs, info = env.reset(seed=1)
    assert obs.shape == (5,) and info["laps"] == 0
    assert env.render().shape == (320, 480, 3)
    env.close()


def test_make_gym_env_without_gymnasium(oval, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_gym(name, *args, **kwargs):
        if name == "gymnasium" or name.startswith("gymnasium."):
            raise ImportError("no gymnasium here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_gym)
    with pytest.raises(ImportError, match=r"\[test\]"):
        sim.make_gym_env(oval)


def test_pose_off_the_map_is_rejected(oval):
    env = sim.RaceEnv(oval)
    with pytest.raises(ValueError, match="off the 480 x 320 map"):
        env.reset(options={"pose": (500, 10, 0)})
    with pytest.raises(ValueError, match="multiple of 15"):
        env.reset(options={"pose": (240, 230, 10)})


@pytest.mark.parametrize("use", ["step", "crashed", "read_radars", "hud_text"])
def test_using_the_env_before_reset_names_the_mistake(oval, use):
    """Before ``reset()`` there is no car: every use says so instead of an AttributeError."""
    env = sim.RaceEnv(oval)
    with pytest.raises(RuntimeError, match=r"call reset\(\) before"):
        attribute = getattr(env, use)
        if callable(attribute):
            attribute(0) if use == "step" else attribute()
