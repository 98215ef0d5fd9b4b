"""``study.stats``: rliable's interval estimates, and conclusion sentences that follow them."""

import warnings
from contextlib import contextmanager

import numpy as np
import pytest

pytest.importorskip("rliable")

from study.stats import aggregates, improvement, mean_difference, performance_profile, verdict


def runs(mean, n=10, tasks=3, sd=0.05, seed=0):
    return np.clip(np.random.default_rng(seed).normal(mean, sd, (n, tasks)), 0, 1)


@contextmanager
def seeded_draws(seed: int):
    """Make rliable's bootstrap draws a function of ``seed``, leaving the caller's random state
    as it was: rliable's ``StratifiedBootstrap`` and ``StratifiedIndependentBootstrap`` draw
    their indices with ``np.random.choice`` from numpy's global state, whatever
    ``random_state`` they are given. ``study.stats`` reproduces those draws from a
    ``RandomState(seed)``; the tests compare it with rliable inside this block."""
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(saved)


@pytest.mark.parametrize("shape", [(10, 6), (1, 1), (7, 2), (3, 1)])
@pytest.mark.slow
def test_aggregates_are_rliables_interval_estimates_bit_for_bit(shape):
    """The same draws and percentiles as rliable's ``get_interval_estimates`` with numpy's
    global state seeded (``seeded_draws``): equal to the last bit, ties (scores rounded to
    0.1) and a single run included."""
    from rliable import library, metrics

    rng = np.random.default_rng(sum(shape))
    scores = {"neat": rng.random(shape), "qlearn": rng.random(shape).round(1)}

    def both(x):
        return np.array([metrics.aggregate_iqm(x), metrics.aggregate_mean(x)])

    with seeded_draws(3):
        point, ci = library.get_interval_estimates(
            scores, both, reps=200, random_state=np.random.RandomState(3)
        )
    ours = aggregates(scores, reps=200, seed=3)
    for name in scores:
        for j, statistic in enumerate(("iqm", "mean")):
            got = ours[name][statistic]
            assert (got.value, got.low, got.high) == (point[name][j], *ci[name][:, j])


@pytest.mark.parametrize(
    ("x_shape", "y_shape"), [((10, 3), (10, 3)), ((7, 2), (4, 2)), ((6,), (6,)), ((1, 1), (3, 1))]
)
@pytest.mark.slow  # importing rliable (and arch) takes about 3 s
def test_mean_difference_is_rliables_interval_estimate_bit_for_bit(x_shape, y_shape):
    """rliable's ``get_interval_estimates`` of mean(X) - mean(Y) with its independent
    bootstrap of X and Y and numpy's global state seeded (``seeded_draws``): equal to the last
    bit, with equal and unequal numbers of runs, one-dimensional scores, ties (scores rounded
    to 0.1) and a single run included."""
    from rliable import library

    rng = np.random.default_rng(len(x_shape) + x_shape[0] + y_shape[0])
    x, y = rng.random(x_shape), rng.random(y_shape).round(1)
    as_runs = [a[:, None] if a.ndim == 1 else a for a in (x, y)]  # (runs, tasks), as rliable's

    def diff(a, b):
        return np.mean(a) - np.mean(b)

    with seeded_draws(3):
        point, ci = library.get_interval_estimates(
            {"d": as_runs}, diff, reps=300, random_state=np.random.RandomState(3)
        )
    got = mean_difference(x, y, reps=300, seed=3)
    assert (got.value, got.low, got.high) == (point["d"], ci["d"][0, 0], ci["d"][1, 0])


@pytest.mark.slow
def test_intervals_contain_the_point_and_shrink_with_more_runs():
    few = aggregates({"a": runs(0.5, n=4)})["a"]["iqm"]
    many = aggregates({"a": runs(0.5, n=40)})["a"]["iqm"]
    for iv in (few, many):
        assert iv.low <= iv.value <= iv.high
    assert (many.high - many.low) < (few.high - few.low)


@pytest.mark.slow
def test_probability_of_improvement_is_near_one_half_for_equal_learners():
    p = improvement(runs(0.5, seed=1), runs(0.5, seed=2), reps=500)  # rliable's P is O(n^2)
    assert p.low < 0.5 < p.high
    assert improvement(runs(0.8, seed=1), runs(0.3, seed=2), reps=500).low > 0.9


@pytest.mark.parametrize(
    ("a_mean", "b_mean", "expected"),
    [
        (0.5, 0.5, "NEAT and Q-learning are not distinguishable on m at 1k steps"),
        (0.8, 0.3, "NEAT is better than Q-learning on m"),
        (0.2, 0.7, "Q-learning is better than NEAT on m"),
    ],
)
@pytest.mark.slow
def test_the_conclusion_sentence_flips_when_the_intervals_say_so(a_mean, b_mean, expected):
    diff = mean_difference(runs(a_mean, seed=3), runs(b_mean, seed=4))
    sentence = verdict(diff, "NEAT", "Q-learning", "on m", "1k steps")
    assert sentence.startswith(expected), sentence


def test_performance_profile_falls_from_one_to_zero():
    tau = np.linspace(0, 1, 11)
    prof, low, high = performance_profile({"a": runs(0.5)}, tau)["a"]
    assert prof[0] == 1.0 and prof[-1] == 0.0
    assert np.all(np.diff(prof) <= 0) and np.all(low <= prof) and np.all(prof <= high)


@pytest.mark.slow
def test_a_run_without_a_result_is_an_error_not_a_silent_gap():
    bad = runs(0.5)
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        aggregates({"a": bad})


@pytest.mark.slow
def test_iqm_intervals_give_rliables_iqm_and_a_band_like_its_interval():
    from rliable import metrics

    from study.stats import iqm_intervals

    stack = np.stack([runs(0.3, n=8, tasks=2, seed=1), runs(0.7, n=8, tasks=2, sd=0.15, seed=2)])
    bands = iqm_intervals(stack, reps=2000)
    for x, band in zip(stack, bands):
        assert band.value == pytest.approx(metrics.aggregate_iqm(x), abs=1e-12)  # the same IQM
        assert band.low <= band.value <= band.high
        reference = aggregates({"x": x}, reps=2000)["x"]["iqm"]
        width = reference.high - reference.low
        assert band.low == pytest.approx(reference.low, abs=0.25 * width)
        assert band.high == pytest.approx(reference.high, abs=0.25 * width)
    assert (bands[0].high - bands[0].low) < (bands[1].high - bands[1].low)  # sd 0.05 < 0.15
    with pytest.raises(ValueError, match="points, runs, tasks"):
        iqm_intervals(runs(0.5))


def rliable_interval(func, *arrays, reps=500):
    """rliable's own point estimate and 95 % percentile interval of ``func`` (the reference).

    500 draws: rliable runs one SciPy test per task and draw, about 5 ms each; at 500 draws our
    bounds and rliable's differ by under a tenth of the interval's width in these cases."""
    from rliable import library

    point, ci = library.get_interval_estimates(
        {"k": arrays if len(arrays) > 1 else arrays[0]}, func, reps=reps,
        random_state=np.random.RandomState(0),
    )  # fmt: skip
    return np.asarray(point["k"]), np.asarray(ci["k"])


@pytest.mark.parametrize(
    ("x_mean", "y_mean", "m"), [(0.5, 0.5, 10), (0.55, 0.5, 7), (0.9, 0.2, 10)]
)
@pytest.mark.slow
def test_probability_of_improvement_is_rliables_statistic_and_interval(x_mean, y_mean, m):
    from rliable import metrics

    x, y = runs(x_mean, n=10, tasks=3, sd=0.1, seed=4), runs(y_mean, n=m, tasks=3, sd=0.1, seed=5)
    ours = improvement(x, y, reps=500)
    point, ci = rliable_interval(metrics.probability_of_improvement, x, y)
    assert ours.value == pytest.approx(float(point), abs=1e-12)  # the same statistic
    width = max(float(ci[1, 0] - ci[0, 0]), 0.02)
    assert ours.low == pytest.approx(float(ci[0, 0]), abs=0.25 * width)
    assert ours.high == pytest.approx(float(ci[1, 0]), abs=0.25 * width)


def test_ties_count_half_in_the_probability_of_improvement():
    same = np.full((4, 2), 0.5)
    assert improvement(same, same, reps=50).value == 0.5
    assert improvement(same + 0.1, same, reps=50).value == 1.0


@pytest.mark.slow
def test_performance_profile_is_rliables_score_distribution_and_interval():
    from rliable import library

    x = runs(0.5, n=10, tasks=3, sd=0.2, seed=6)
    taus = np.linspace(0, 1, 11)
    fractions, low, high = performance_profile({"x": x}, taus, reps=2000)["x"]
    np.random.seed(0)
    ref, ref_ci = library.create_performance_profile({"x": x}, taus, reps=2000)
    np.testing.assert_allclose(fractions, ref["x"], atol=1e-12)
    width = np.maximum(ref_ci["x"][1] - ref_ci["x"][0], 0.05)
    assert np.all(np.abs(low - ref_ci["x"][0]) <= 0.25 * width + 1e-9)
    assert np.all(np.abs(high - ref_ci["x"][1]) <= 0.25 * width + 1e-9)


@pytest.mark.slow
def test_mean_difference_and_aggregates_are_the_same_on_every_call_whatever_numpys_state():
    """rliable draws from numpy's global random state: each call seeds it (and restores the
    caller's), so a rebuilt report states the same intervals."""
    x, y = runs(0.8, n=5, tasks=2, seed=9), runs(0.6, n=5, tasks=2, seed=10)
    first, agg = mean_difference(x, y, reps=500), aggregates({"x": x}, reps=500)
    np.random.seed(123)
    np.random.random(17)
    caller = np.random.get_state()[1].copy()
    assert mean_difference(x, y, reps=500) == first
    assert aggregates({"x": x}, reps=500) == agg
    assert np.array_equal(np.random.get_state()[1], caller)  # the caller's state is untouched
    assert mean_difference(x, y, reps=500, seed=1) != first


@pytest.mark.parametrize("shape", [(1,), (3,), (4,), (7, 5), (2, 9, 4), (0,)])
def test_iqm_is_scipys_quarter_trimmed_mean_bit_for_bit(shape):
    """``study.stats.iqm`` replaces ``scipy.stats.trim_mean(x, 0.25, axis)``: equal floats on
    every axis and on the whole array, ties and sizes that 4 does not divide included."""
    from scipy.stats import trim_mean

    from study.stats import iqm

    rng = np.random.default_rng(len(shape))
    x = rng.normal(size=shape).round(1)  # rounded: ties
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the mean of no values: nan, as scipy
        cases = [(None, trim_mean(x, 0.25, axis=None), iqm(x))]
        cases += [(a, trim_mean(x, 0.25, axis=a), iqm(x, axis=a)) for a in range(x.ndim)]
    for axis, expected, got in cases:
        np.testing.assert_array_equal(got, expected, err_msg=f"axis={axis}")
