"""qlearn.fast (the flat-offset fast path) equals QLearner's textbook methods, bit for bit."""

import numpy as np
import pytest

from qlearn import QLearner, StateError, train
from qlearn.fast import FlatTable, choose
from qlearn.mdp import TabularEnv, cliff_gridworld, random_mdp
from qlearn.rng import BufferedUniform


def textbook_train(env, agent, episodes, max_steps, seed, epsilon):
    """``train`` written with act and update only (no fast path), for comparison."""
    returns = []
    for k in range(episodes):
        agent.epsilon = epsilon(agent.episodes_trained)
        state, _ = env.reset(seed=seed if k == 0 else None)
        action, total, t = agent.act(state), 0.0, 0
        while True:
            nxt, reward, terminated, truncated, _ = env.step(action)
            t += 1
            truncated = truncated or t >= max_steps
            agent.update(state, action, reward, nxt, terminated)
            total += reward
            if terminated or truncated:
                break
            state, action = nxt, agent.act(nxt)
        agent.episodes_trained += 1
        returns.append(total)
    return returns


@pytest.mark.parametrize("mdp", [cliff_gridworld(), random_mdp(seed=2)], ids=["cliff", "random"])
def test_train_on_the_fast_path_equals_a_textbook_loop(mdp):
    def schedule(e):
        return max(0.05, 0.9 - 0.02 * e)

    fast_agent = QLearner(mdp.n_states, mdp.n_actions, alpha=0.5, gamma=0.95, epsilon=0.0, seed=4)
    slow_agent = QLearner(mdp.n_states, mdp.n_actions, alpha=0.5, gamma=0.95, epsilon=0.0, seed=4)
    history = train(TabularEnv(mdp), fast_agent, 50, max_steps=40, seed=9, epsilon=schedule)
    returns = textbook_train(TabularEnv(mdp), slow_agent, 50, 40, 9, schedule)
    assert history.returns == returns
    assert np.array_equal(fast_agent.q, slow_agent.q)
    assert fast_agent.updates == slow_agent.updates
    assert fast_agent.uniforms.state() == slow_agent.uniforms.state()


def test_flat_offsets_are_ravel_multi_index_times_n_actions():
    q = np.zeros((3, 4, 5, 2))
    table = FlatTable(q)
    for state in [(0, 0, 0), (2, 3, 4), (1, 2, 3)]:
        assert table.offset(state) == np.ravel_multi_index(state, (3, 4, 5)) * 2
        assert table.offset(list(state)) == table.offset(np.array(state)) == table.offset(state)
    with pytest.raises(StateError, match="component 2 = 5"):
        table.offset((0, 0, 5))
    table.flat[table.offset((1, 2, 3)) + 1] = 7.0
    assert q[1, 2, 3, 1] == 7.0  # the flat view writes through


@pytest.mark.parametrize("epsilon", [0.0, 0.3, 1.0])
def test_choose_draws_like_act_on_rows_with_ties(epsilon):
    rows = [[0.0, 0.0, 0.0], [1.0, 3.0, 3.0], [5.0, 1.0, 2.0], [2.0, 2.0, 2.0]]
    agent = QLearner(len(rows), 3, alpha=0.5, gamma=0.9, epsilon=epsilon, seed=8)
    agent.q = np.array(rows)
    stream = BufferedUniform(np.random.default_rng(8))
    for k in range(2000):
        s = k % len(rows)
        assert choose(rows[s], epsilon, stream) == agent.act(s)
    assert stream.state() == agent.uniforms.state()


def test_greedy_on_the_fast_path_is_argmax_of_the_row():
    agent = QLearner((4, 5), 3, alpha=0.5, gamma=0.9, epsilon=0.1, seed=0)
    agent.q = np.random.default_rng(1).integers(0, 3, size=(4, 5, 3)).astype(float)  # ties
    for state in np.ndindex(4, 5):
        assert agent.greedy(state) == int(np.argmax(agent.q[state]))
