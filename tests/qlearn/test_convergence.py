"""Q-learning converges to Q* computed exactly by value iteration, and its greedy policy is optimal.

Behaviour is uniformly random (epsilon = 1): Q-learning is off-policy, so it still learns Q*,
and every state-action pair keeps being visited. On the deterministic MDPs alpha = 1 (the
study's eq. (1)) reaches Q* exactly; on the stochastic one alpha decays so the estimates
average over transitions, and the stated tolerance is 0.1 in max-norm (Q* there lies between
6.8 and 7.6; over seeds 0-9 the measured max error with this budget was 0.013-0.056).
"""

import numpy as np
import pytest

from qlearn import Constant, ExponentialDecay, QLearner, evaluate, train
from qlearn.mdp import TabularEnv, chain, cliff_gridworld, random_mdp, reachable, value_iteration


def learn(mdp, gamma, episodes, max_steps, alpha, seed=0):
    agent = QLearner(mdp.n_states, mdp.n_actions, alpha=1.0, gamma=gamma, epsilon=1.0, seed=seed)
    train(TabularEnv(mdp), agent, episodes, max_steps=max_steps, alpha=alpha, seed=seed)
    return agent


def assert_greedy_is_optimal(agent, q_star, states):
    for s in np.flatnonzero(states):
        assert q_star[s, agent.greedy(int(s))] == pytest.approx(q_star[s].max(), abs=1e-9), s


def test_value_iteration_matches_the_chains_closed_form():
    n, gamma = 6, 0.9
    q = value_iteration(chain(n), gamma)
    right = gamma ** (n - 2 - np.arange(n - 1))
    np.testing.assert_allclose(q[:-1, 1], right, atol=1e-10)
    left = gamma * np.concatenate([[right[0]], right[:-1]])
    np.testing.assert_allclose(q[:-1, 0], left, atol=1e-10)
    assert (q[-1] == 0).all()


def test_value_iteration_gives_the_cliff_walks_known_optimal_return():
    q = value_iteration(cliff_gridworld(4, 12), gamma=1.0)
    assert q[36].max() == pytest.approx(-13.0)  # start: up, 11 x right, down
    assert q[36, 1] == pytest.approx(-100.0 - 13.0)  # "right" falls into the cliff


def test_chain_eq_1_converges_exactly():
    mdp, gamma = chain(8), 0.9
    agent = learn(mdp, gamma, episodes=300, max_steps=60, alpha=1.0)
    q_star = value_iteration(mdp, gamma)
    np.testing.assert_allclose(agent.q, q_star, atol=1e-12)
    assert_greedy_is_optimal(agent, q_star, ~mdp.terminal)


@pytest.mark.slow
def test_cliff_gridworld_converges_and_the_greedy_walk_is_optimal():
    mdp, gamma = cliff_gridworld(4, 12), 0.95
    agent = learn(mdp, gamma, episodes=800, max_steps=200, alpha=1.0)
    q_star = value_iteration(mdp, gamma)
    live = reachable(mdp) & ~mdp.terminal
    np.testing.assert_allclose(agent.q[live], q_star[live], atol=1e-9)
    assert_greedy_is_optimal(agent, q_star, live)
    walk = evaluate(TabularEnv(mdp), agent, 1, max_steps=100)
    assert walk.returns == [-13.0] and walk.terminated == [True]


@pytest.mark.slow
def test_random_stochastic_mdp_converges_within_tolerance():
    mdp, gamma = random_mdp(n_states=6, n_actions=3, branching=3, seed=0), 0.9
    q_star = value_iteration(mdp, gamma)
    gaps = np.diff(np.sort(q_star, axis=1)[:, -2:], axis=1)
    assert gaps.min() > 0.05  # the optimal action is unique everywhere (a property of seed 0)
    alpha = ExponentialDecay.reaching(0.5, 0.002, 6000)
    agent = learn(mdp, gamma, episodes=6000, max_steps=50, alpha=alpha)
    assert np.abs(agent.q - q_star).max() < 0.1
    assert_greedy_is_optimal(agent, q_star, np.ones(mdp.n_states, dtype=bool))


@pytest.mark.slow
def test_constant_large_alpha_on_the_stochastic_mdp_does_not_settle():
    # Contrast for the test above: without a decaying alpha the error stays large, so the
    # tolerance there is a real property of the schedule, not of the MDP.
    mdp, gamma = random_mdp(n_states=6, n_actions=3, branching=3, seed=0), 0.9
    agent = learn(mdp, gamma, episodes=1000, max_steps=50, alpha=Constant(0.9))
    assert np.abs(agent.q - value_iteration(mdp, gamma)).max() > 0.1
