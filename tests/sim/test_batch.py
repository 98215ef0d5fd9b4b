import numpy as np
import pytest

import sim
from sim.drivers import follow_walls


def noisy_policy(rng, noise):
    def act(obs):
        a = follow_walls(obs)
        flip = rng.random(len(a)) < noise
        return np.where(flip, rng.integers(0, 6, len(a)), a)

    return act


def test_batch_agrees_with_race_env_car_for_car(oval):
    n, steps = 24, 300
    rng = np.random.default_rng(0)
    batch = sim.BatchRace(oval, n)
    obs, _ = batch.reset()
    envs = [sim.RaceEnv(oval) for _ in range(n)]
    singles = [e.reset()[0] for e in envs]
    assert np.array_equal(np.stack(singles), obs)
    policy = noisy_policy(rng, noise=np.linspace(0.0, 0.5, n))
    done = np.zeros(n, dtype=bool)
    for _ in range(steps):
        actions = policy(obs)
        obs, reward, term, trunc, info = batch.step(actions)
        for i, env in enumerate(envs):
            if done[i]:
                assert reward[i] == 0.0 and term[i]
                continue
            o, r, te, tr, inf = env.step(int(actions[i]))
            assert np.array_equal(o, obs[i])
            assert (r, te, tr) == (reward[i], term[i], trunc[i])
            for key in info:
                assert inf[key] == info[key][i], key
            done[i] = te
    # the test means something only if cars both crashed and lapped along the way
    assert done.any() and (~done).any() and info["laps"].max() >= 1
    assert (info["lap_time"] > 0).any() and (info["progress"] < 0).sum() < n


def test_crashed_cars_stay_crashed_and_frozen(oval):
    batch = sim.BatchRace(oval, 3)
    batch.reset()
    for _ in range(60):
        obs, reward, term, trunc, info = batch.step(np.zeros(3, dtype=np.int64))
    assert term.all()
    frozen = (info["x"].copy(), info["distance"].copy())
    obs, reward, term, trunc, info = batch.step(np.array([1, 2, 0]))
    assert term.all() and (reward == 0).all()
    assert np.array_equal(frozen[0], info["x"]) and np.array_equal(frozen[1], info["distance"])
    batch.reset()
    assert batch.alive.all()


def test_truncation_and_shapes(oval):
    batch = sim.BatchRace(oval, 5, max_steps=10)
    obs, info = batch.reset(seed=1)
    assert obs.shape == (5, 5) and obs.dtype == np.float32
    for _ in range(10):
        obs, reward, term, trunc, info = batch.step(follow_walls(obs))
    assert reward.shape == term.shape == trunc.shape == (5,)
    assert trunc.all() and not term.any()


def test_bad_actions(oval):
    batch = sim.BatchRace(oval, 4)
    batch.reset()
    with pytest.raises(sim.ActionError, match="shape"):
        batch.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(sim.ActionError, match="outside"):
        batch.step(np.array([0, 1, 6, 0]))
    with pytest.raises(sim.ActionError, match="integer"):
        batch.step(np.zeros(4))
    with pytest.raises(ValueError, match="n_cars"):
        sim.BatchRace(oval, 0)


def test_reset_poses_are_checked(oval):
    batch = sim.BatchRace(oval, 2)
    with pytest.raises(ValueError, match="shape"):
        batch.reset(options={"poses": np.zeros((3, 3))})
    with pytest.raises(ValueError, match="on the 480 x 320 map"):
        batch.reset(options={"poses": [[240, 230, 0], [240, 400, 0]]})
    obs, _ = batch.reset(options={"poses": [[240, 230, 0], [240, 230, 180]]})
    assert obs[0, 2] != obs[1, 2]  # facing opposite ways, the front radars differ
