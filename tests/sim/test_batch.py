import numpy as np
import pytest

import sim
from sim import batch_kernel
from sim.baselines import follow_walls

STEPS = [
    False,
    pytest.param(
        True, marks=pytest.mark.skipif(not batch_kernel.AVAILABLE, reason="numba not installed")
    ),
]
"""The two steps of BatchRace: numpy, and the numba-compiled loop (when numba is installed)."""


def noisy_policy(rng, noise):
    def act(obs):
        a = follow_walls(obs)
        flip = rng.random(len(a)) < noise
        return np.where(flip, rng.integers(0, 6, len(a)), a)

    return act


def drive_side_by_side(track, n, steps, max_laps=None, seed=0, compiled=False, actions=None):
    """Step a BatchRace and n RaceEnvs with the same noisy wall follower; assert that every
    car's observation, reward, flags and info agree exactly at every step."""
    rng = np.random.default_rng(seed)
    actions = actions or sim.STUDY_ACTIONS
    batch = sim.BatchRace(track, n, max_laps=max_laps, compiled=compiled, actions=actions)
    obs, _ = batch.reset()
    envs = [sim.RaceEnv(track, max_laps=max_laps, actions=actions) for _ in range(n)]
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
    return info, done


@pytest.mark.parametrize("compiled", STEPS)
@pytest.mark.slow
def test_batch_agrees_with_race_env_car_for_car(oval, compiled):
    info, done = drive_side_by_side(oval, 24, 300, compiled=compiled)
    # the test means something only if cars both crashed and lapped along the way
    n = 24
    assert done.any() and (~done).any() and info["laps"].max() >= 1
    assert (info["lap_time"] > 0).any() and (info["progress"] < 0).sum() < n


@pytest.mark.parametrize("compiled", STEPS)
@pytest.mark.slow
def test_batch_agrees_with_race_env_when_cars_finish_their_laps(oval, compiled):
    """With max_laps, cars that finish stop (terminated, reward 0, frozen) like crashed ones."""
    info, done = drive_side_by_side(oval, 24, 500, max_laps=2, seed=1, compiled=compiled)
    assert info["finished"].sum() >= 2 and info["crashed"].sum() >= 2
    assert (info["laps"][info["finished"]] == 2).all() and done[info["finished"]].all()


@pytest.mark.parametrize("compiled", STEPS)
@pytest.mark.slow
def test_turns_on_the_spot_agree_with_race_env(oval, compiled):
    """The study's "a pure turn covers no distance" (``sim.actions.in_place``): the batch's
    numpy and compiled steps keep such a car where it is, as RaceEnv does."""
    actions = sim.ACTION_SETS["study_in_place"]
    info, done = drive_side_by_side(oval, 16, 300, seed=2, compiled=compiled, actions=actions)
    assert done.any() and info["laps"].max() >= 1  # cars crashed and lapped
    batch = sim.BatchRace(oval, 2, actions=actions, compiled=compiled)
    batch.reset()
    before = batch.px.copy(), batch.py.copy(), batch.distance.copy()
    batch.step([1, 0])  # car 0 turns left on the spot, car 1 speeds up
    assert batch.px[0] == before[0][0] and batch.py[0] == before[1][0]
    assert batch.distance[0] == before[2][0] and batch.distance[1] > before[2][1]
    assert batch.heading[0] == (batch.heading[1] + 1) % (360 // 15)


STATE = "px py heading speed distance laps next_checkpoint checkpoints steps progress".split()
STATE += "lap_progress lap_time alive finished radars".split()


@pytest.mark.parametrize("compiled", STEPS)
@pytest.mark.slow
def test_step_running_moves_the_cars_exactly_as_step(oval, compiled):
    """step_running (with either step) against the numpy step."""
    n = 30
    rng = np.random.default_rng(4)
    a = sim.BatchRace(oval, n, max_laps=1, compiled=False)
    b = sim.BatchRace(oval, n, max_laps=1, compiled=compiled)
    obs, _ = a.reset()
    b.reset()
    policy = noisy_policy(rng, noise=np.linspace(0.0, 0.4, n))
    laps = 0
    for _ in range(400):
        actions = policy(obs)
        obs, *_ = a.step(actions)
        b.step_running(actions[b.running_index])
        laps += b.laps_gained
        for key in STATE:
            assert np.array_equal(getattr(a, key), getattr(b, key)), key
        assert np.array_equal(a.running_index, np.flatnonzero(a.running))
    assert laps == b.laps.sum() >= 1 and b.finished.any() and not b.alive.all()
    with pytest.raises(sim.ActionError, match="shape"):
        b.step_running(np.zeros(n + 1, dtype=np.int64))


@pytest.mark.skipif(not batch_kernel.AVAILABLE, reason="numba not installed")
@pytest.mark.slow
def test_a_driver_s_own_compiled_loop_hands_back_the_same_state(oval):
    """A driver that calls ``batch_kernel.advance`` itself (``kernel_arguments``) and hands the
    clock and running cars back (``kernel_stepped``) leaves the BatchRace as ``step_running``
    does; then ``step_running`` carries on from there."""
    n = 30
    rng = np.random.default_rng(4)
    a = sim.BatchRace(oval, n, max_laps=1, compiled=True)
    b = sim.BatchRace(oval, n, max_laps=1, compiled=True)
    a.reset()
    b.reset()
    policy = noisy_policy(rng, noise=np.linspace(0.0, 0.4, n))
    arguments = b.kernel_arguments()
    for t in range(1, 301):
        actions = policy(a.radars)
        a.step_running(actions[a.running_index])
        if t <= 200:  # the driver's own loop
            running = b.running_index.copy()
            laps, n_still = batch_kernel.advance(running, actions[running], t, *arguments)
            b.kernel_stepped(t, arguments[-3][:n_still], laps)  # still: the running cars
        else:
            b.step_running(actions[b.running_index])
        for key in STATE:
            assert np.array_equal(getattr(a, key), getattr(b, key)), key
        assert np.array_equal(a.running_index, b.running_index)
        assert a.laps_gained == b.laps_gained
    assert not b.alive.all()
    numpy_step = sim.BatchRace(oval, 2, compiled=False)
    numpy_step.reset()
    with pytest.raises(RuntimeError, match="compiled"):
        numpy_step.kernel_arguments()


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


@pytest.mark.parametrize("compiled", STEPS)
def test_a_car_that_crashes_inside_a_checkpoint_does_not_collect_it(oval, compiled):
    """The first checkpoint (390, 160, r 50) sits by the oval's east wall: heading north from
    (415, 160) collects it; heading east, the same step ends in the wall, inside the circle."""
    batch = sim.BatchRace(oval, 2, compiled=compiled)
    batch.reset(options={"poses": [[415, 160, 90], [415, 160, 0]]})
    _, reward, term, _, info = batch.step(np.array([0, 0]))
    assert list(info["checkpoints"]) == [1, 0] and list(term) == [False, True]
    for angle, i in ((90, 0), (0, 1)):
        env = sim.RaceEnv(oval)
        env.reset(options={"pose": (415, 160, angle)})
        _, r, te, _, one = env.step(0)
        assert (r, te, one["checkpoints"]) == (reward[i], term[i], info["checkpoints"][i])


def test_compiled_needs_numba(oval, monkeypatch):
    monkeypatch.setattr(batch_kernel, "AVAILABLE", False)
    with pytest.raises(ImportError, match="numba"):
        sim.BatchRace(oval, 2, compiled=True)
    assert not sim.BatchRace(oval, 2).compiled  # the numpy step, by default without numba


def eager_info(batch):
    """The info arrays computed directly from a BatchRace's state (what step used to build)."""
    return {
        "distance": batch.distance.copy(),
        "speed": batch.speed,
        "angle": batch.heading * batch.params.turn_step,
        "x": batch.cx,
        "y": batch.cy,
        "checkpoints": batch.checkpoints.copy(),
        "next_checkpoint": batch.next_checkpoint.copy(),
        "laps": batch.laps.copy(),
        "steps": batch.steps.copy(),
        "crashed": ~batch.alive,
        "finished": batch.finished.copy(),
        "progress": batch.progress.copy(),
        "step_progress": batch.step_progress.copy(),
        "lap_progress": batch.lap_progress.copy(),
        "lap_steps": batch.steps - batch.lap_start,
        "lap_time": batch.lap_time.copy(),
    }


@pytest.mark.parametrize("compiled", STEPS)
def test_lazy_info_is_the_state_of_its_step_read_later(oval, compiled):
    """Each step's info, read only after later steps, equals the state right after its step,
    key for key (same dtypes), and each array is the caller's own."""
    n = 16
    batch = sim.BatchRace(oval, n, max_laps=1, compiled=compiled)
    obs, info = batch.reset()
    assert dict(info).keys() == eager_info(batch).keys() and len(info) == 16
    policy = noisy_policy(np.random.default_rng(2), noise=np.linspace(0.0, 0.4, n))
    kept = []
    for _ in range(250):
        obs, _, _, _, info = batch.step(policy(obs))
        kept.append((info, eager_info(batch)))
    assert batch.laps.max() >= 1 and not batch.alive.all()  # laps and crashes happened
    for info, want in kept:
        for key, value in want.items():
            got = info[key]
            assert got.dtype == value.dtype and np.array_equal(got, value), key
    last, want = kept[-1]
    last["laps"][:] = 99  # an array the caller owns: writing it changes nothing else
    assert last["laps"] is last["laps"] and (last["laps"] == 99).all()
    assert np.array_equal(batch.laps, want["laps"]) and not (batch.laps == 99).any()
    assert np.array_equal(last.copy()["distance"], want["distance"])
    with pytest.raises(KeyError):
        last["lap_times"]


REWARD_NAMES = list(sim.rewards.REWARDS)


@pytest.mark.skipif(not batch_kernel.AVAILABLE, reason="numba not installed")
@pytest.mark.parametrize("reward", [*REWARD_NAMES, "callable"])
def test_compiled_step_equals_numpy_step_bit_for_bit(oval, reward):
    """Every return of step, with each named reward (computed in the kernel) and with a
    reward the kernel does not know (called from Python)."""
    if reward == "callable":
        reward = lambda cp, lap, crashed, distance, progress: progress * 0.5 - crashed  # noqa: E731
    n = 20
    a = sim.BatchRace(oval, n, max_laps=1, max_steps=40, reward=reward, compiled=False)
    b = sim.BatchRace(oval, n, max_laps=1, max_steps=40, reward=reward, compiled=True)
    obs, _ = a.reset(seed=3)
    b.reset(seed=3)
    policy = noisy_policy(np.random.default_rng(3), noise=np.linspace(0.0, 0.3, n))
    truncated = np.zeros(n, dtype=bool)
    for _ in range(260):
        actions = policy(obs)
        out_a, out_b = a.step(actions), b.step(actions)
        obs = out_a[0]
        truncated |= out_a[3]
        for x, y in zip(out_a[:4], out_b[:4]):
            assert x.dtype == y.dtype and np.array_equal(x, y)
        assert out_a[4].keys() == out_b[4].keys()
        for key in out_a[4]:
            assert np.array_equal(out_a[4][key], out_b[4][key]), key
    assert a.finished.any() and not a.alive.all() and truncated.any()  # all three endings


@pytest.mark.slow
def test_kernel_rewards_are_sim_rewards():
    """batch_kernel.reward_of gives what sim.rewards gives, for every reward and event."""
    r = sim.rewards
    values = np.array([r.CHECKPOINT_REWARD, r.FINISH_REWARD, r.CRASH_PENALTY], dtype=float)
    for name, fn in sim.rewards.REWARDS.items():
        rid = batch_kernel.REWARD_IDS[name]
        events = [(cp, lap, crashed) for cp in (0, 1) for lap in (0, 1) for crashed in (0, 1)]
        for cp, lap, crashed in events:
            for distance, progress in [(0.0, 0.0), (1234.0, 17.25), (20000.0, -3.5)]:
                want = float(fn(cp, lap, crashed, distance, progress))
                got = batch_kernel.reward_of(rid, values, cp, lap, crashed, distance, progress)
                assert got == want, (name, cp, lap, crashed, distance, progress)
