"""QLearner: the update against hand-computed values, epsilon-greedy behaviour, seeds, errors."""

import numpy as np
import pytest

from qlearn import ActionError, QLearner, QLearnError, RewardError, StateError

STUDY_SHAPE = (11, 11, 11, 11, 11)


def make(shape=(3,), n_actions=2, **kw):
    params = {"alpha": 0.5, "gamma": 0.9, "epsilon": 0.0, "seed": 0} | kw
    return QLearner(shape, n_actions, **params)


def test_table_has_the_study_shape_and_initial_value():
    agent = QLearner(STUDY_SHAPE, 6, alpha=0.8, gamma=0.99, epsilon=0.8, initial_value=1.5)
    assert agent.q.shape == (11, 11, 11, 11, 11, 6)
    assert (agent.q == 1.5).all()


def test_hand_computed_bellman_step():
    agent = make(shape=(2, 2), n_actions=3)
    agent.q[0, 1] = [1.0, 2.0, 3.0]
    agent.q[1, 0] = [4.0, -1.0, 0.5]
    td = agent.update((0, 1), 2, 1.0, (1, 0), terminated=False)
    # target = 1 + 0.9 * max(4, -1, 0.5) = 4.6; TD error = 4.6 - 3 = 1.6; new = 3 + 0.5 * 1.6
    assert td == pytest.approx(1.6)
    assert agent.q[0, 1, 2] == pytest.approx(3.8)
    assert agent.q[0, 1, :2].tolist() == [1.0, 2.0]
    assert agent.q[1, 0].tolist() == [4.0, -1.0, 0.5]


def test_alpha_one_is_the_study_eq_1():
    agent = make(shape=(3,), n_actions=2, alpha=1.0, gamma=0.99)
    agent.q[0] = [123.0, -7.0]
    agent.q[2] = [0.25, 2.0]
    agent.update(0, 0, 0.5, 2, terminated=False)
    # Q(s,a) = r + gamma max Q(s',a'): the old value 123 is gone (up to round-off in q + (t - q))
    assert agent.q[0, 0] == pytest.approx(0.5 + 0.99 * 2.0, rel=1e-14)


def test_terminated_does_not_bootstrap_truncated_does():
    agent = make(alpha=1.0, gamma=0.9)
    agent.q[1] = [10.0, 20.0]
    agent.update(0, 0, 1.0, 1, terminated=True)
    assert agent.q[0, 0] == 1.0
    assert agent.step_update(0, 1, 1.0, 1, terminated=False, truncated=True) is None
    assert agent.q[0, 1] == 1.0 + 0.9 * 20.0


def test_greedy_is_the_lowest_maximal_action_and_act_with_epsilon_zero_breaks_ties_randomly():
    agent = make(shape=(2,), n_actions=4, epsilon=0.0)
    agent.q[0] = [0.0, 5.0, 1.0, 5.0]
    assert agent.greedy(0) == 1
    picks = [agent.act(0) for _ in range(400)]
    assert set(picks) == {1, 3}
    assert 150 < picks.count(1) < 250
    agent.q[1] = [0.0, 0.0, 9.0, 0.0]
    assert {agent.act(1) for _ in range(50)} == {2}


def test_epsilon_one_is_uniform_over_actions():
    agent = make(shape=(1,), n_actions=5, epsilon=1.0)
    agent.q[0] = [0, 0, 0, 0, 100.0]
    counts = np.bincount([agent.act(0) for _ in range(5000)], minlength=5)
    assert (abs(counts - 1000) < 150).all(), counts


def test_epsilon_fraction_of_random_actions():
    agent = make(shape=(1,), n_actions=2, epsilon=0.2)
    agent.q[0] = [1.0, 0.0]
    picks = [agent.act(0) for _ in range(10_000)]
    # action 1 only comes from exploration, half of the time: 0.2 * 0.5 = 10 %
    assert 0.08 < picks.count(1) / len(picks) < 0.12


def _run(agent, n=3000, fused=False):
    rng = np.random.default_rng(42)
    states = [tuple(s) for s in rng.integers(0, 11, size=(n, 5)).tolist()]
    rewards = rng.normal(size=n).tolist()
    actions = []
    a = agent.act(states[0])
    for k in range(n - 1):
        actions.append(a)
        done = k == n - 2
        if fused:
            a = agent.step_update(states[k], a, rewards[k], states[k + 1], False, done)
        else:
            agent.update(states[k], a, rewards[k], states[k + 1], False)
            a = None if done else agent.act(states[k + 1])
    return actions


@pytest.mark.slow
def test_same_seed_same_run_bit_for_bit_and_different_seed_differs():
    def fresh(seed):
        return QLearner(STUDY_SHAPE, 6, alpha=0.5, gamma=0.99, epsilon=0.3, seed=seed)

    a, b, c = fresh(7), fresh(7), fresh(8)
    ra, rb, rc = _run(a), _run(b), _run(c)
    assert ra == rb and np.array_equal(a.q, b.q)
    assert ra != rc


@pytest.mark.slow
def test_step_update_equals_update_then_act_bit_for_bit():
    def fresh():
        return QLearner(STUDY_SHAPE, 6, alpha=0.5, gamma=0.99, epsilon=0.3, seed=3)

    a, b = fresh(), fresh()
    assert _run(a, fused=False) == _run(b, fused=True)
    assert np.array_equal(a.q, b.q)
    assert a.updates == b.updates == 2999


def test_step_update_sees_its_own_write_when_next_state_is_the_same():
    agent = make(shape=(1,), n_actions=2, alpha=1.0, gamma=0.0, epsilon=0.0)
    agent.q[0] = [0.0, 1.0]
    # action 0 gets reward 5 and the agent stays in state 0: the next greedy action must be 0
    assert agent.step_update(0, 0, 5.0, 0, False) == 0


def test_caller_generator_is_used():
    rng = np.random.default_rng(5)
    agent = make(shape=(1,), n_actions=3, epsilon=1.0, seed=rng)
    assert agent.rng is rng
    agent.act(0)
    assert rng.bit_generator.state != np.random.default_rng(5).bit_generator.state


def test_one_dimensional_table_takes_ints_and_one_tuples():
    agent = make(shape=5, n_actions=2)
    agent.q[3] = [0.0, 1.0]
    assert agent.greedy(3) == agent.greedy((3,)) == agent.greedy(np.int64(3)) == 1


def test_state_errors_name_the_component():
    agent = make(shape=(11, 11), n_actions=2)
    with pytest.raises(StateError, match=r"component 1 = 11 is outside 0..10"):
        agent.act((0, 11))
    with pytest.raises(StateError, match="component 0 = -1"):
        agent.greedy((-1, 0))
    with pytest.raises(StateError, match="has 3 components"):
        agent.update((0, 0, 0), 0, 0.0, (0, 0), False)
    with pytest.raises(StateError, match="not an integer"):
        agent.act((0.5, 1))
    with pytest.raises(StateError, match="outside"):
        agent.update((0, 0), 0, 0.0, (0, 12), False)


def test_action_and_reward_errors():
    agent = make()
    with pytest.raises(ActionError, match="action 2 is outside 0..1"):
        agent.update(0, 2, 0.0, 1, False)
    with pytest.raises(ActionError, match="not an integer"):
        agent.update(0, 0.5, 0.0, 1, False)
    for bad in (float("nan"), float("inf"), "1"):
        with pytest.raises(RewardError, match="finite"):
            agent.update(0, 0, bad, 1, False)
    assert (agent.q == 0).all()


def test_bad_hyperparameters_and_table_assignment():
    with pytest.raises(QLearnError, match="alpha must be a number in"):
        make(alpha=1.5)
    with pytest.raises(QLearnError, match="epsilon"):
        make(epsilon=float("nan"))
    with pytest.raises(QLearnError, match="n_actions"):
        QLearner((3,), 0, alpha=0.5, gamma=0.9, epsilon=0.1)
    agent = make()
    with pytest.raises(StateError, match="shape"):
        agent.q = np.zeros((4, 2))
    agent.q = np.ones((3, 2))
    assert agent.values(1).tolist() == [1.0, 1.0]


def test_step_update_matches_unfused_calls_when_states_repeat_often():
    # Two states only, so s' == s happens on about half of the steps (the fused path's patch).
    def fresh():
        return QLearner(2, 3, alpha=0.7, gamma=0.9, epsilon=0.2, seed=11)

    rng = np.random.default_rng(0)
    states = rng.integers(0, 2, size=2000).tolist()
    rewards = rng.integers(-2, 3, size=2000).astype(float).tolist()
    a, b = fresh(), fresh()
    act_a = act_b = a.act(states[0])
    assert b.act(states[0]) == act_a
    for k in range(len(states) - 1):
        s, r, s2 = states[k], rewards[k], states[k + 1]
        a.update(s, act_a, r, s2, False)
        act_a = a.act(s2)
        act_b = b.step_update(s, act_b, r, s2, False)
        assert act_a == act_b, k
    assert np.array_equal(a.q, b.q)
