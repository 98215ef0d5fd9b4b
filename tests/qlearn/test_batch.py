"""BatchQLearner, train_batch: learner k is, bit for bit, a QLearner trained alone with seed k."""

import numpy as np
import pytest

from qlearn import (
    BatchQLearner,
    Constant,
    ExponentialDecay,
    LinearDecay,
    QLearner,
    QLearnError,
    RewardError,
    StateError,
    StepDecay,
    train,
    train_batch,
)
from qlearn.mdp import TabularEnv, TabularVectorEnv, chain, cliff_gridworld, random_mdp

K = 4
LEARNER_SEEDS = [10, 11, 12, 13]
ENV_SEED = 100  # env k gets ENV_SEED + k, as Gymnasium's vector reset does

# (mdp, the env's own time limit, train's max_steps): env truncation, max_steps truncation
# (which train_batch resolves with a reset_mask reset) and terminal states all occur.
CASES = {
    "stochastic": (random_mdp(n_states=6, n_actions=3, branching=3, seed=0), None, 20),
    "cliff": (cliff_gridworld(4, 12), 100, None),
    "cliff-max-steps": (cliff_gridworld(4, 12), 100, 30),
}


def sequential(mdp, env_max, loop_max, episodes, params, schedules=None):
    """K QLearners trained one by one with ``train`` on K TabularEnvs."""
    agents, histories = [], []
    for k in range(K):
        agent = QLearner(mdp.n_states, mdp.n_actions, seed=LEARNER_SEEDS[k], **params[k])
        kwargs = schedules[k] if schedules else {}
        env = TabularEnv(mdp, max_steps=env_max)
        n = episodes[k] if isinstance(episodes, list) else episodes
        history = train(env, agent, n, max_steps=loop_max, seed=ENV_SEED + k, **kwargs)
        agents.append(agent)
        histories.append(history)
    return agents, histories


def batched(mdp, env_max, loop_max, episodes, params, schedules=None):
    per = {name: [p[name] for p in params] for name in params[0]}
    batch = BatchQLearner(mdp.n_states, mdp.n_actions, seeds=LEARNER_SEEDS, **per)
    kwargs = {}
    if schedules:
        kwargs = {name: [s[name] for s in schedules] for name in schedules[0]}
    env = TabularVectorEnv(mdp, K, max_steps=env_max)
    histories = train_batch(env, batch, episodes, max_steps=loop_max, seed=ENV_SEED, **kwargs)
    return batch, histories


def assert_same_learners(agents, histories, batch, batch_histories):
    for k, agent in enumerate(agents):
        assert np.array_equal(batch.q[k], agent.q), k
        assert batch_histories[k] == histories[k], k
        twin = batch.learner(k)
        assert np.array_equal(twin.q, agent.q)
        assert twin.rng.bit_generator.state == agent.rng.bit_generator.state
        assert twin.uniforms.pending() == agent.uniforms.pending()
        assert (twin.episodes_trained, twin.updates) == (agent.episodes_trained, agent.updates)
        assert (twin.alpha, twin.gamma, twin.epsilon) == (agent.alpha, agent.gamma, agent.epsilon)
        assert twin.epsilon_schedule == agent.epsilon_schedule
        assert twin.alpha_schedule == agent.alpha_schedule


SAME = [{"alpha": 0.5, "gamma": 0.9, "epsilon": 0.3}] * K


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.slow
def test_train_batch_equals_k_sequential_train_runs_bit_for_bit(case):
    mdp, env_max, loop_max = CASES[case]
    schedules = [{"epsilon": LinearDecay(0.9, 0.05, 25)}] * K  # at its floor for the last 15
    agents, histories = sequential(mdp, env_max, loop_max, 40, SAME, schedules)
    batch, batch_histories = batched(mdp, env_max, loop_max, 40, SAME, schedules)
    assert_same_learners(agents, histories, batch, batch_histories)
    if case == "stochastic":  # every episode cut by max_steps: the reset_mask path
        assert all(all(h.truncated) and not any(h.terminated) for h in histories)
    else:  # episodes of different lengths: the learners really desynchronise
        assert max(len(set(h.lengths)) for h in histories) > 1
    assert len({tuple(h.returns) for h in histories}) == K  # and the learners really differ


@pytest.mark.parametrize("case", ["stochastic", "cliff-max-steps"])
@pytest.mark.slow
def test_per_learner_hyperparameters_and_schedules_seeds_by_hyperparameters(case):
    mdp, env_max, loop_max = CASES[case]
    params = [
        {"alpha": 0.5, "gamma": 0.9, "epsilon": 0.3},
        {"alpha": 1.0, "gamma": 0.99, "epsilon": 0.1},
        {"alpha": 0.1, "gamma": 0.5, "epsilon": 1.0},
        {"alpha": 0.7, "gamma": 0.0, "epsilon": 0.0},
    ]
    schedules = [
        {"epsilon": LinearDecay(1.0, 0.1, 20), "alpha": ExponentialDecay(0.9, 0.2, 0.97)},
        {"epsilon": Constant(0.2), "alpha": 0.4},
        {"epsilon": 0.5, "alpha": LinearDecay(0.2, 0.9, 10)},
        {"epsilon": ExponentialDecay(0.8, 0.01, 0.9), "alpha": Constant(1.0)},
    ]
    agents, histories = sequential(mdp, env_max, loop_max, 40, params, schedules)
    batch, batch_histories = batched(mdp, env_max, loop_max, 40, params, schedules)
    assert_same_learners(agents, histories, batch, batch_histories)
    assert len({h.epsilons[5] for h in histories}) == K


@pytest.mark.parametrize("case", ["cliff", "cliff-max-steps"])
@pytest.mark.slow
def test_step_schedules_follow_each_learners_own_steps_as_train_does(case):
    """A schedule by environment steps (``StepDecay``) reads learner k's own step count at its
    episode starts; the learners' episodes differ in length, so their values part."""
    mdp, env_max, loop_max = CASES[case]
    schedules = [
        {"epsilon": StepDecay(0.9, 0.05, 400 + 100 * k), "alpha": StepDecay(0.8, 0.4, 300,
                                                                            form="linear")}
        for k in range(K)
    ]  # fmt: skip
    agents, histories = sequential(mdp, env_max, loop_max, 40, SAME, schedules)
    batch, batch_histories = batched(mdp, env_max, loop_max, 40, SAME, schedules)
    assert_same_learners(agents, histories, batch, batch_histories)
    for h, s in zip(histories, schedules):
        starts = [sum(h.lengths[:e]) for e in range(len(h.lengths))]
        assert h.alphas == [s["alpha"](t) for t in starts]


@pytest.mark.slow
def test_learners_with_different_episode_counts_stop_at_their_own_boundary():
    mdp, env_max, loop_max = CASES["cliff-max-steps"]
    episodes = [5, 30, 0, 12]
    agents, histories = sequential(mdp, env_max, loop_max, episodes, SAME)
    batch, batch_histories = batched(mdp, env_max, loop_max, episodes, SAME)
    assert_same_learners(agents, histories, batch, batch_histories)
    assert [len(h) for h in batch_histories] == episodes


@pytest.mark.slow
def test_callback_stops_one_learner_and_sees_its_records():
    mdp, env_max, _ = CASES["cliff"]
    seen = []

    def stop_learner_1_after_3(k, record, batch):
        seen.append((k, record.episode))
        return k == 1 and record.episode == 2

    batch = BatchQLearner(mdp.n_states, mdp.n_actions, seeds=LEARNER_SEEDS, **SAME[0])
    env = TabularVectorEnv(mdp, K, max_steps=env_max)
    histories = train_batch(env, batch, 6, seed=0, callback=stop_learner_1_after_3)
    assert [len(h) for h in histories] == [6, 3, 6, 6]
    assert batch.episodes_trained.tolist() == [6, 3, 6, 6]
    for k in range(K):
        assert [e for j, e in seen if j == k] == list(range(len(histories[k])))


@pytest.mark.slow
def test_batch_methods_equal_qlearner_methods_step_by_step():
    shape, n_actions = (3, 4), 3  # a small table: ties and s' == s happen often
    params = {"alpha": 0.6, "gamma": 0.9, "epsilon": 0.25}
    agents = [QLearner(shape, n_actions, seed=s, **params) for s in LEARNER_SEEDS]
    batch = BatchQLearner(shape, n_actions, seeds=LEARNER_SEEDS, **params)
    rng = np.random.default_rng(0)
    states = rng.integers(0, [3, 4], size=(K, 2))
    actions = batch.act(states)
    assert actions.tolist() == [a.act(tuple(s)) for a, s in zip(agents, states.tolist())]
    for _ in range(3000):
        nxt = rng.integers(0, [3, 4], size=(K, 2))
        rewards = rng.integers(-2, 3, size=K).astype(float)
        term = rng.random(K) < 0.1
        trunc = rng.random(K) < 0.05
        got = batch.step_update(states, actions, rewards, nxt, term, trunc)
        want = [
            a.step_update(tuple(s), int(u), float(r), tuple(n), bool(t), bool(c))
            for a, s, u, r, n, t, c in zip(
                agents, states.tolist(), actions, rewards, nxt.tolist(), term, trunc
            )
        ]
        assert got.tolist() == [-1 if w is None else w for w in want]
        actions, ended = got, np.flatnonzero(got < 0)
        if ended.size:  # those episodes ended: their learners act afresh
            actions[ended] = batch.act(nxt[ended], learners=ended)
            assert actions[ended].tolist() == [agents[k].act(tuple(nxt[k])) for k in ended]
        states = nxt
    for k, agent in enumerate(agents):
        assert np.array_equal(batch.q[k], agent.q)
        assert batch.greedy(states)[k] == agent.greedy(tuple(states[k].tolist()))
        assert np.array_equal(batch.values(states)[k], agent.values(tuple(states[k].tolist())))


def test_update_returns_the_td_errors_of_qlearner_update():
    agents = [QLearner(5, 2, alpha=0.5, gamma=0.9, epsilon=0.0, seed=s) for s in range(3)]
    batch = BatchQLearner(5, 2, seeds=range(3), alpha=0.5, gamma=0.9, epsilon=0.0)
    for a in agents:
        a.q[3] = [1.0, 4.0]
    batch.q[:, 3] = [1.0, 4.0]
    td = batch.update(np.array([0, 1, 2]), np.array([0, 1, 0]), np.array([1.0, 2.0, -1.0]),
                      np.array([3, 3, 3]), np.array([False, True, False]))  # fmt: skip
    want = [a.update(s, u, r, 3, t) for a, s, u, r, t in
            zip(agents, [0, 1, 2], [0, 1, 0], [1.0, 2.0, -1.0], [False, True, False])]  # fmt: skip
    assert td.tolist() == want == [1.0 + 0.9 * 4.0, 2.0, -1.0 + 0.9 * 4.0]
    assert all(np.array_equal(batch.q[k], a.q) for k, a in enumerate(agents))


@pytest.mark.slow
def test_from_learners_and_learner_round_trip_and_continue_identically():
    mdp, env_max, _ = CASES["cliff"]
    agents, _ = sequential(mdp, env_max, None, 20, SAME)
    batch = BatchQLearner.from_learners(agents)
    for k, agent in enumerate(agents):
        assert np.array_equal(batch.learner(k).q, agent.q)
    # cliff episodes depend only on the actions, so a fresh env continues exactly
    more = train_batch(TabularVectorEnv(mdp, K, max_steps=env_max), batch, 15, seed=ENV_SEED)
    for k, agent in enumerate(agents):
        alone = train(TabularEnv(mdp, max_steps=env_max), agent, 15, seed=ENV_SEED + k)
        assert alone.returns == more[k].returns
        assert np.array_equal(batch.q[k], agent.q)
    batch.q[0, 0, 0] = 123.0
    assert agents[0].q[0, 0] != 123.0  # copies, not views


def test_batch_file_round_trip_and_per_learner_files(tmp_path):
    mdp, env_max, loop_max = CASES["stochastic"]
    batch, _ = batched(mdp, env_max, loop_max, 10, SAME)
    batch.metadata[2]["track"] = "oval"
    batch.save(tmp_path / "batch.npz")
    back = BatchQLearner.load(tmp_path / "batch.npz")
    assert np.array_equal(back.q, batch.q)
    assert back.metadata[2] == {"track": "oval"}
    for k in range(K):
        batch.learner(k).save(tmp_path / f"learner{k}.npz")
        alone = QLearner.load(tmp_path / f"learner{k}.npz")
        assert alone.header() == back.learner(k).header() == batch.learner(k).header()
    states = np.zeros((K, 1), dtype=np.int64)
    assert back.act(states).tolist() == batch.act(states).tolist()


@pytest.mark.slow
def test_train_30_save_load_train_30_equals_train_60(tmp_path):
    """Resume at an episode boundary: the random stream's state is saved with the tables."""
    mdp, env_max, loop_max = CASES["cliff-max-steps"]
    straight, straight_h = batched(mdp, env_max, loop_max, 60, SAME)
    first, first_h = batched(mdp, env_max, loop_max, 30, SAME)
    first.save(tmp_path / "b.npz")
    resumed = BatchQLearner.load(tmp_path / "b.npz")
    env = TabularVectorEnv(mdp, K, max_steps=env_max)
    second_h = train_batch(env, resumed, 30, max_steps=loop_max, seed=ENV_SEED)
    assert np.array_equal(resumed.q, straight.q)
    for k in range(K):
        assert first_h[k].returns + second_h[k].returns == straight_h[k].returns
        assert first_h[k].epsilons + second_h[k].epsilons == straight_h[k].epsilons
        assert resumed.learner(k).header() == straight.learner(k).header()


@pytest.mark.slow
def test_gymnasium_sync_vector_env_with_same_step_autoreset_matches_train():
    gym = pytest.importorskip("gymnasium")
    from gymnasium.vector import AutoresetMode, SyncVectorEnv

    def make():
        return gym.make("CliffWalking-v1")

    vec = SyncVectorEnv([make] * K, autoreset_mode=AutoresetMode.SAME_STEP)
    batch = BatchQLearner(48, 4, seeds=LEARNER_SEEDS, alpha=1.0, gamma=0.95, epsilon=0.5)
    batch_h = train_batch(vec, batch, 25, max_steps=60, seed=ENV_SEED)
    for k in range(K):
        agent = QLearner(48, 4, alpha=1.0, gamma=0.95, epsilon=0.5, seed=LEARNER_SEEDS[k])
        history = train(make(), agent, 25, max_steps=60, seed=ENV_SEED + k)
        assert np.array_equal(batch.q[k], agent.q)
        assert batch_h[k].returns == history.returns
        assert batch_h[k].truncated == history.truncated
    assert any(any(h.truncated) for h in batch_h) and any(any(h.terminated) for h in batch_h)


def test_next_step_autoreset_env_is_refused():
    gym = pytest.importorskip("gymnasium")
    vec = gym.vector.SyncVectorEnv([lambda: gym.make("CliffWalking-v1")] * 2)
    batch = BatchQLearner(48, 4, seeds=[0, 1], alpha=1.0, gamma=0.95, epsilon=0.5)
    with pytest.raises(QLearnError, match="same-step autoreset"):
        train_batch(vec, batch, 1)
    with pytest.raises(QLearnError, match="3 envs for 2 learners"):
        train_batch(TabularVectorEnv(chain(4), 3), batch, 1)


class NanRewardAt:
    """A TabularVectorEnv whose env 2 returns a NaN reward at its 4th step."""

    def __init__(self, mdp, n):
        self.inner = TabularVectorEnv(mdp, n)
        self.num_envs, self.metadata, self.steps = n, self.inner.metadata, 0

    def reset(self, **kw):
        return self.inner.reset(**kw)

    def step(self, actions):
        obs, rewards, term, trunc, info = self.inner.step(actions)
        self.steps += 1
        if self.steps == 4:
            rewards = rewards.copy()
            rewards[2] = np.nan
        return obs, rewards, term, trunc, info


def test_nan_reward_names_learner_episode_and_step_and_leaves_tables_unchanged():
    mdp = random_mdp(seed=1)
    batch = BatchQLearner(mdp.n_states, mdp.n_actions, seeds=range(3), alpha=0.5, gamma=0.9,
                          epsilon=0.3)  # fmt: skip
    with pytest.raises(RewardError, match=r"learner 2: episode 0: step 4: reward .*nan"):
        train_batch(NanRewardAt(mdp, 3), batch, 2, max_steps=50, seed=0)
    assert batch.updates.tolist() == [3, 3, 3]  # the 4th step updated no table


@pytest.mark.filterwarnings("ignore:overflow encountered")
def test_overflowing_reward_is_refused_in_the_batch():
    batch = BatchQLearner(2, 1, seeds=[0, 1], alpha=1.0, gamma=1.0, epsilon=0.0)
    batch.q[:, 1, 0] = 1e308
    message = r"learner 1: reward 1e\+308 would make Q\[\(\(0,\), 0\)\] = inf \(not finite\)"
    with pytest.raises(RewardError, match=message):
        batch.update(np.array([0, 0]), np.array([0, 0]), np.array([0.0, 1e308]),
                     np.array([0, 1]), np.array([False, False]))  # fmt: skip
    assert (batch.q[:, 0, 0] == 0.0).all()


def test_bad_states_and_actions_name_the_learner():
    batch = BatchQLearner((3, 3), 2, seeds=[0, 1, 2], alpha=0.5, gamma=0.9, epsilon=0.1)
    with pytest.raises(StateError, match=r"learner 1: state \(0, 3\): component 1 = 3"):
        batch.act(np.array([[0, 0], [0, 3], [1, 1]]))
    with pytest.raises(StateError, match="not an integer"):
        batch.act(np.array([[0, 0], [0, 0.5], [1, 1]]))
    with pytest.raises(StateError, match=r"shape \(2, 2\), expected \(3, 2\)"):
        batch.act(np.zeros((2, 2), dtype=int))
    with pytest.raises(QLearnError, match="action 2 is outside 0..1"):
        s = np.zeros((3, 2), dtype=int)
        batch.update(s, np.array([0, 2, 0]), np.zeros(3), s, np.zeros(3, dtype=bool))
    with pytest.raises(QLearnError, match="alpha\\[1\\] must be a number in"):
        BatchQLearner(3, 2, seeds=[0, 1], alpha=[0.5, 2.0], gamma=0.9, epsilon=0.1)
    with pytest.raises(QLearnError, match="3 entries for 2 learners"):
        BatchQLearner(3, 2, seeds=[0, 1], alpha=[0.5] * 3, gamma=0.9, epsilon=0.1)


def test_tabular_vector_env_equals_tabular_envs_step_by_step():
    mdp = random_mdp(n_states=8, n_actions=2, branching=4, seed=3)
    vec = TabularVectorEnv(mdp, 3, max_steps=7)
    singles = [TabularEnv(mdp, max_steps=7) for _ in range(3)]
    obs, _ = vec.reset(seed=[5, 6, 7])
    assert obs.tolist() == [e.reset(seed=s)[0] for e, s in zip(singles, [5, 6, 7])]
    rng = np.random.default_rng(0)
    for _ in range(200):
        actions = rng.integers(0, 2, size=3)
        obs, rewards, term, trunc, info = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, te, tr, _ = env.step(int(actions[i]))
            assert (rewards[i], term[i], trunc[i]) == (r, te, tr)
            if te or tr:
                assert info["_final_obs"][i] and info["final_obs"][i] == o
                o, _ = env.reset()
            assert obs[i] == o
