"""Schedules: hand-computed values, floors, the ``reaching`` constructor, and bad parameters."""

import pytest

from qlearn import Constant, ExponentialDecay, LinearDecay, ScheduleError, StepDecay
from qlearn.schedules import as_schedule, schedule_at, schedule_from_dict, schedule_to_dict


def test_exponential_decay_multiplies_each_episode_down_to_the_floor():
    s = ExponentialDecay(start=0.8, end=0.1, rate=0.5)
    assert [s(k) for k in range(5)] == [0.8, 0.4, 0.2, 0.1, 0.1]
    assert s(1000) == 0.1


def test_exponential_reaching_hits_the_floor_at_the_given_episode():
    s = ExponentialDecay.reaching(0.8, 0.001, 15_000)
    assert s(0) == 0.8
    assert s(7_500) == pytest.approx((0.8 * 0.001) ** 0.5)
    assert s(15_000) == pytest.approx(0.001)
    assert s(14_000) > 0.001
    assert s(30_000) == 0.001


def test_linear_decay_is_a_straight_line_then_constant():
    s = LinearDecay(start=0.8, end=0.4, steps=4)
    assert [s(k) for k in range(6)] == pytest.approx([0.8, 0.7, 0.6, 0.5, 0.4, 0.4])
    up = LinearDecay(0.0, 1.0, 2)
    assert up(1) == 0.5


def test_constant_and_as_schedule():
    assert Constant(0.3)(0) == Constant(0.3)(99) == 0.3
    assert as_schedule(0.25)(7) == 0.25
    s = LinearDecay(1.0, 0.0, 10)
    assert as_schedule(s) is s
    with pytest.raises(ScheduleError):
        as_schedule("fast")


def test_schedules_are_frozen_and_round_trip_through_dicts():
    s = ExponentialDecay(0.8, 0.001, 0.999)
    with pytest.raises(AttributeError):
        s.rate = 0.5
    for sched in (s, LinearDecay(0.8, 0.4, 100), Constant(0.1)):
        assert schedule_from_dict(schedule_to_dict(sched)) == sched
    with pytest.raises(ScheduleError, match="unknown schedule kind"):
        schedule_from_dict({"kind": "Cosine"})


@pytest.mark.parametrize(
    "make",
    [
        lambda: ExponentialDecay(0.8, 0.9, 0.99),
        lambda: ExponentialDecay(0.8, 0.1, 1.5),
        lambda: ExponentialDecay(0.8, 0.1, 0.0),
        lambda: ExponentialDecay(float("nan"), 0.1, 0.9),
        lambda: ExponentialDecay.reaching(0.8, 0.0, 100),
        lambda: LinearDecay(0.8, 0.1, 0),
        lambda: Constant(float("inf")),
    ],
)
def test_bad_parameters_raise_schedule_error(make):
    with pytest.raises(ScheduleError):
        make()


def test_negative_episode_is_rejected():
    with pytest.raises(ScheduleError, match="episode >= 0"):
        LinearDecay(1.0, 0.0, 5)(-1)


# --- StepDecay: the decay by environment steps ---------------------------------------------


def test_step_decay_exponential_hits_hand_computed_values_and_the_floor_exactly():
    s = StepDecay(start=0.8, end=0.2, env_steps=1000)
    assert s(0) == 0.8
    assert s(500) == pytest.approx(0.4)  # 0.8 * (0.2 / 0.8) ** 0.5 = 0.8 * 0.5
    assert s(250) == pytest.approx(0.8 * 0.25**0.25)
    assert s(999) > 0.2
    assert s(1000) == s(10**9) == 0.2  # exactly the floor from the stated step on


def test_step_decay_linear_is_a_straight_line_in_steps():
    s = StepDecay(start=0.8, end=0.4, env_steps=400, form="linear")
    assert [s(t) for t in (0, 100, 200, 300, 400, 401)] == pytest.approx(
        [0.8, 0.7, 0.6, 0.5, 0.4, 0.4]
    )


def test_schedule_at_reads_each_schedule_on_its_own_clock():
    by_steps, by_episodes = StepDecay(1.0, 0.5, 10, form="linear"), LinearDecay(1.0, 0.5, 10)
    assert schedule_at(by_steps, episode=2, env_steps=5) == pytest.approx(0.75)
    assert schedule_at(by_episodes, episode=2, env_steps=5) == pytest.approx(0.9)
    assert schedule_at(Constant(0.3), episode=7, env_steps=10**6) == 0.3


def test_step_decay_round_trips_and_bad_parameters_are_named():
    s = StepDecay(0.8, 0.001, 150_000)
    assert schedule_from_dict(schedule_to_dict(s)) == s
    assert schedule_to_dict(s) == {"kind": "StepDecay", "start": 0.8, "end": 0.001,
                                   "env_steps": 150_000, "form": "exponential"}  # fmt: skip
    for bad, word in [
        (lambda: StepDecay(0.8, 0.1, 0), "env_steps"),
        (lambda: StepDecay(0.8, 0.0, 10), "end"),
        (lambda: StepDecay(0.8, 0.9, 10, form="linear"), "end"),
        (lambda: StepDecay(0.8, 0.1, 10, form="cosine"), "form"),
    ]:
        with pytest.raises(ScheduleError, match=word):
            bad()
    with pytest.raises(ScheduleError, match="env_steps >= 0"):
        s(-1)


def test_qconfig_decay_steps_gives_step_schedules_and_zero_keeps_table_i():
    from qlearn import QConfig

    cfg = QConfig(decay_steps=30_000)
    assert cfg.epsilon_schedule() == StepDecay(0.8, 0.001, 30_000)
    assert cfg.alpha_schedule() == StepDecay(0.8, 0.4, 30_000)
    assert QConfig(decay_steps=500, decay="linear").alpha_schedule().form == "linear"
    assert QConfig().epsilon_schedule() == ExponentialDecay.reaching(0.8, 0.001, 15_000)
    with pytest.raises(ValueError, match="decay_steps"):
        QConfig(decay_steps=-1)


def test_train_sets_a_step_schedule_from_the_steps_before_each_episode():
    from qlearn import QLearner, train
    from qlearn.mdp import TabularEnv, cliff_gridworld

    mdp = cliff_gridworld()
    agent = QLearner(mdp.n_states, mdp.n_actions, alpha=0.5, gamma=1.0, epsilon=0.5, seed=0)
    schedule = StepDecay(0.5, 0.05, 300, form="linear")
    history = train(TabularEnv(mdp, max_steps=50), agent, 20, epsilon=schedule)
    starts = [sum(history.lengths[:e]) for e in range(20)]
    assert history.epsilons == [schedule(t) for t in starts]
    assert len(set(history.lengths)) > 1  # episodes of different lengths: not an episode clock
    assert agent.updates == sum(history.lengths)
