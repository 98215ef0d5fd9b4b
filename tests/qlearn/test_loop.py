"""train / evaluate: Gymnasium protocol, terminated vs truncated, schedules, callbacks, seeds."""

import numpy as np
import pytest

from qlearn import (
    Discretizer,
    LinearDecay,
    ObservationError,
    QLearner,
    RewardError,
    StateError,
    evaluate,
    print_progress,
    train,
)
from qlearn.mdp import TabularEnv, chain, cliff_gridworld


class TwoStepEnv:
    """0 -> 1 -> end. The last step pays 1 and ends ``terminated`` or ``truncated``."""

    def __init__(self, ending="terminated", reward=1.0, obs=None):
        self.ending, self.reward, self.obs = ending, reward, obs
        self.resets = []

    def reset(self, *, seed=None, options=None):
        self.resets.append(seed)
        self.t = 0
        return (self.obs if self.obs is not None else 0), {"start": True}

    def step(self, action):
        self.t += 1
        if self.t == 1:
            return 1, 0.0, False, False, {}
        done = self.ending == "terminated"
        return 2, self.reward, done, not done, {"laps": 3, "speed": np.float32(1.5)}


def agent_for(n_states=3, **kw):
    params = {"alpha": 1.0, "gamma": 0.5, "epsilon": 0.0, "seed": 0} | kw
    return QLearner(n_states, 1, **params)


def test_terminated_last_step_is_not_bootstrapped():
    agent = agent_for()
    agent.q[2] = 100.0
    history = train(TwoStepEnv("terminated"), agent, 1)
    assert agent.q[1, 0] == 1.0
    assert agent.q[0, 0] == 0.0  # 0 + 0.5 * max Q(1), and Q(1) was still 0 at that update
    assert history.terminated == [True] and history.truncated == [False]


def test_truncated_last_step_is_bootstrapped():
    agent = agent_for()
    agent.q[2] = 100.0
    history = train(TwoStepEnv("truncated"), agent, 1)
    assert agent.q[1, 0] == 1.0 + 0.5 * 100.0
    assert history.truncated == [True] and history.terminated == [False]


def test_max_steps_truncates_and_bootstraps():
    agent = agent_for()
    agent.q[1] = 8.0
    history = train(TwoStepEnv("terminated"), agent, 1, max_steps=1)
    assert history.lengths == [1] and history.truncated == [True]
    assert agent.q[0, 0] == 0.0 + 0.5 * 8.0


def test_history_records_returns_lengths_infos_and_schedules():
    agent = agent_for()
    env = TwoStepEnv()
    history = train(env, agent, 4, epsilon=LinearDecay(0.4, 0.0, 2), alpha=0.5, seed=11)
    assert history.returns == [1.0] * 4 and history.lengths == [2] * 4
    assert history.epsilons == pytest.approx([0.4, 0.2, 0.0, 0.0])
    assert history.alphas == [0.5] * 4
    assert history.infos[0] == {"laps": 3, "speed": np.float32(1.5)}
    assert env.resets == [11, None, None, None]
    assert agent.episodes_trained == 4
    assert history.meta["mode"] == "train" and history.meta["gamma"] == 0.5


def test_resumed_training_continues_the_schedule():
    agent = agent_for()
    train(TwoStepEnv(), agent, 3, epsilon=LinearDecay(0.5, 0.0, 5))
    history = train(TwoStepEnv(), agent, 3)  # no schedule given: the agent's own continues
    assert history.epsilons == pytest.approx([0.2, 0.1, 0.0])


def test_callback_sees_each_episode_and_can_stop_training():
    seen = []

    def stop_after_two(record, agent):
        seen.append((record.episode, record.total_reward, record.length))
        return record.episode == 1

    history = train(TwoStepEnv(), agent_for(), 10, callback=stop_after_two)
    assert seen == [(0, 1.0, 2), (1, 1.0, 2)] and len(history) == 2


def test_print_progress_reports_window_means(capsys):
    train(TwoStepEnv(), agent_for(), 4, callback=print_progress(every=2))
    lines = capsys.readouterr().out.splitlines()
    assert lines == [
        "episode 2: mean reward 1.000 epsilon 0.0000",
        "episode 4: mean reward 1.000 epsilon 0.0000",
    ]


def test_evaluate_is_greedy_and_does_not_learn():
    mdp = chain(5)
    agent = QLearner(5, 2, alpha=1.0, gamma=0.9, epsilon=1.0, seed=0)
    agent.q[:, 1] = 1.0  # "right" everywhere
    before = agent.q.copy()
    history = evaluate(TabularEnv(mdp), agent, 3, max_steps=50)
    assert np.array_equal(agent.q, before) and agent.updates == 0
    assert history.returns == [1.0] * 3 and history.lengths == [4] * 3
    assert history.epsilons == [None] * 3 and history.meta["mode"] == "evaluate"


def test_same_seeds_reproduce_a_whole_training_run_bit_for_bit():
    def run(agent_seed, env_seed):
        agent = QLearner(48, 4, alpha=0.5, gamma=0.9, epsilon=0.3, seed=agent_seed)
        h = train(TabularEnv(cliff_gridworld()), agent, 30, max_steps=100, seed=env_seed)
        return agent.q, h.returns

    q1, r1 = run(1, 2)
    q2, r2 = run(1, 2)
    q3, r3 = run(9, 2)
    assert np.array_equal(q1, q2) and r1 == r2
    assert not np.array_equal(q1, q3)


def test_discretizer_as_state_of_and_nan_observation():
    class Continuous(TwoStepEnv):
        def step(self, action):
            obs, r, term, trunc, info = super().step(action)
            return np.array([0.9 if obs == 1 else 0.1]), r, term, trunc, info

    agent = QLearner(2, 1, alpha=1.0, gamma=0.5, epsilon=0.0, seed=0)
    d = Discretizer(0.0, 1.0, 2)
    train(Continuous(obs=np.array([0.2])), agent, 1, state_of=d)
    assert agent.q[:, 0].tolist() == [0.0, 1.0]
    with pytest.raises(ObservationError, match="episode 1: .*NaN"):
        train(Continuous(obs=np.array([np.nan])), agent, 1, state_of=d)


def test_float_observation_without_state_of_is_a_clear_error():
    with pytest.raises(ObservationError, match="pass state_of=Discretizer"):
        train(TwoStepEnv(obs=0.5), agent_for(), 1)


def test_nan_reward_from_the_env_is_reported_in_training_and_evaluation():
    message = "episode 0: step 2: reward must be a finite number, got nan"
    with pytest.raises(RewardError, match=message):
        train(TwoStepEnv(reward=float("nan")), agent_for(), 1)
    with pytest.raises(RewardError, match=message):
        evaluate(TwoStepEnv(reward=float("nan")), agent_for(), 1)


def test_observation_outside_the_table_is_a_state_error():
    with pytest.raises(StateError, match="outside 0..1"):
        train(TwoStepEnv(), agent_for(n_states=2), 1)


def test_a_reward_that_would_overflow_the_table_is_refused_naming_episode_and_step():
    agent = agent_for(gamma=1.0)
    agent.q[2] = 1e308
    before = agent.q.copy()
    message = r"episode 0: step 2: reward 1e\+308 would make Q\[\(\(1,\), 0\)\] = inf"
    with pytest.raises(RewardError, match=message):
        train(TwoStepEnv("truncated", reward=1e308), agent, 1)
    assert np.isfinite(agent.q).all()
    assert np.array_equal(agent.q, before)  # step 1 wrote Q[0] = 0 + 1 * max Q[1] = 0


def test_a_float32_reward_is_learned_in_float64_arithmetic():
    # float32 + a Python float stays float32 under numpy 2's promotion rules; the loop converts
    agents = [agent_for(alpha=0.3, gamma=0.9), agent_for(alpha=0.3, gamma=0.9)]
    for agent, reward in zip(agents, [np.float32(0.1), float(np.float32(0.1))], strict=True):
        agent.q[2] = 1 / 3
        train(TwoStepEnv("truncated", reward=reward), agent, 5)
    assert np.array_equal(agents[0].q, agents[1].q)
    assert agents[0].q[1, 0] != np.float32(agents[0].q[1, 0])  # not rounded to float32


def test_train_30_save_load_train_30_equals_train_60(tmp_path):
    """Resume at an episode boundary, bit for bit: the random stream is saved with the table."""
    from qlearn.mdp import random_mdp

    def fresh():
        return QLearner(6, 3, alpha=0.5, gamma=0.9, epsilon=0.0, seed=3)

    schedule = LinearDecay(1.0, 0.05, 40)
    mdp = random_mdp(seed=4)
    straight = fresh()
    whole = train(TabularEnv(mdp), straight, 60, max_steps=25, epsilon=schedule, seed=8)
    env, first = TabularEnv(mdp), fresh()
    part1 = train(env, first, 30, max_steps=25, epsilon=schedule, seed=8)
    first.save(tmp_path / "q.npz")
    resumed = QLearner.load(tmp_path / "q.npz")  # the schedule comes back from the file
    part2 = train(env, resumed, 30, max_steps=25)  # the same env continues its own stream
    assert np.array_equal(resumed.q, straight.q)
    assert part1.returns + part2.returns == whole.returns
    assert part1.epsilons + part2.epsilons == whole.epsilons
    assert resumed.uniforms.state() == straight.uniforms.state()
    assert (resumed.episodes_trained, resumed.updates) == (60, straight.updates)


def test_train_extends_a_history_restored_from_rows_as_one_uninterrupted_run(tmp_path):
    """A resumed run's log: the rows of the first part, read back, extended by the second part
    equal the uninterrupted run's History, record for record."""
    from qlearn import History
    from qlearn.mdp import random_mdp

    def fresh():
        return QLearner(6, 3, alpha=0.5, gamma=0.9, epsilon=0.0, seed=3)

    schedule, mdp = LinearDecay(1.0, 0.05, 20), random_mdp(seed=4)
    whole = train(TabularEnv(mdp), fresh(), 20, max_steps=25, epsilon=schedule, seed=8)
    env, first = TabularEnv(mdp), fresh()
    part1 = train(env, first, 12, max_steps=25, epsilon=schedule, seed=8)
    first.save(tmp_path / "q.npz")
    restored = History.from_rows([record.to_row(()) for record in part1.records()])
    seen = []
    resumed = QLearner.load(tmp_path / "q.npz")
    extended = train(
        env, resumed, 8, max_steps=25, history=restored,
        callback=lambda record, agent: seen.append(len(restored)),
    )  # fmt: skip
    assert extended is restored and seen == list(range(13, 21))  # appended before the callback
    assert [r.to_row(()) for r in extended.records()] == [r.to_row(()) for r in whole.records()]
    assert extended.meta["episodes_trained_before"] == 12  # set: the restored one had none


def test_train_refuses_a_history_that_does_not_end_at_the_learners_episode_count():
    from qlearn import History, QLearnError

    agent = agent_for()
    train(TwoStepEnv(), agent, 3)
    short = History.from_rows([train(TwoStepEnv(), agent_for(), 2).record(0).to_row(())])
    with pytest.raises(QLearnError, match="ends before episode 1, but the learner has trained 3"):
        train(TwoStepEnv(), agent, 1, history=short)


def test_a_resumed_train_numbers_its_history_from_the_learners_episode_count():
    agent = agent_for()
    train(TwoStepEnv(), agent, 3)
    later = train(TwoStepEnv(), agent, 2)
    assert later.first_episode == 3 and [r["episode"] for r in later.rows()] == [3, 4]
