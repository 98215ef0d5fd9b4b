"""Schedules: hand-computed values, floors, the ``reaching`` constructor, and bad parameters."""

import pytest

from qlearn import Constant, ExponentialDecay, LinearDecay, ScheduleError
from qlearn.schedules import as_schedule, schedule_from_dict, schedule_to_dict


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
