"""Statistics a reviewer would accept: rliable's interval estimates, and sentences from them.

Following Agarwal et al. (2021), "Deep RL at the Edge of the Statistical Precipice", every
aggregate is given with a 95 % stratified-bootstrap confidence interval, as their library,
rliable, computes it (``rliable.library.get_interval_estimates``). Each statistic and its
bootstrap is written here with numpy, because rliable's per-draw Python loop took most of a
report's time, and is tested against rliable (the IQM and mean intervals of ``aggregates`` and
the interval of ``mean_difference`` bit for bit, with rliable's own draws); a report needs
neither rliable nor scipy. The statistics: the interquartile mean
(IQM, the mean of the middle 50 % of runs, robust to outlier seeds) and the mean of a score
over runs (seeds) and tasks (tracks), the probability of improvement P(X > Y), and performance
profiles (the fraction of runs above each score threshold). Henderson et al. (2018), "Deep RL
that Matters", is why there are many seeds and why a difference is claimed only when its
interval excludes zero: ``verdict`` writes "X is better" only then, and "not distinguishable at
this budget" otherwise.

Score arrays are shaped ``(runs, tasks)``: one row per seed, one column per track.

Implements: the statistics of the report (issue: rliable aggregates, P(improvement), profiles).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CONFIDENCE = 0.95
PERCENTILES = (100 * (1 - CONFIDENCE) / 2, 100 - 100 * (1 - CONFIDENCE) / 2)
"""The percentiles of a 95 % percentile interval: the same two floats as rliable's bootstrap
(arch) computes from its ``confidence_interval_size``, so its intervals are reproduced bit for
bit."""
DEFAULT_REPS = 2000


def iqm(x: np.ndarray, axis: int | None = None) -> np.ndarray:
    """The interquartile mean along ``axis`` (all of ``x`` when None): the mean of what is
    left when the lowest and highest quarter of the values are cut, ``int(n / 4)`` each, as
    rliable's ``metrics.aggregate_iqm`` (a 25 % trimmed mean) defines it.

    The middle values are found with one ``np.partition``, not a sort. It gives what scipy's
    ``trim_mean(x, 0.25, axis)`` gives, bit for bit (tested): importing ``scipy.stats``
    costs about 2.5 s, more than a small report's statistics."""
    a = np.asarray(x, dtype=float)
    if axis is None:
        a, axis = a.ravel(), 0
    n = a.shape[axis]
    cut = int(0.25 * n)
    middle = np.partition(a, (cut, n - cut - 1), axis) if n else a
    return np.mean(np.take(middle, np.arange(cut, n - cut), axis=axis), axis=axis)


@dataclass(frozen=True)
class Interval:
    """A point estimate with its confidence interval."""

    value: float
    low: float
    high: float

    def excludes(self, x: float) -> bool:
        return self.low > x or self.high < x

    def sign(self) -> int:
        """+1 when the whole interval is above 0, -1 when below, 0 when it includes 0 (for a
        difference of means: which side is better, or not distinguishable)."""
        return 1 if self.low > 0 else -1 if self.high < 0 else 0

    def fmt(self, digits: int = 2) -> str:
        return f"{self.value:.{digits}f} [{self.low:.{digits}f}, {self.high:.{digits}f}]"


def aggregates(scores: dict[str, np.ndarray], reps: int = DEFAULT_REPS, seed: int = 0):
    """IQM and mean of each learner's ``(runs, tasks)`` scores, with 95 % CIs:
    ``{learner: {"iqm": Interval, "mean": Interval}}``.

    rliable's ``library.get_interval_estimates`` with its ``StratifiedBootstrap`` (the runs
    resampled with replacement within each task) and the percentile interval, written with
    numpy: the same draws (``np.random.choice`` of the run indices, one ``(runs, tasks)`` array
    per draw, from a ``RandomState`` seeded with ``seed`` and shared by the learners in order:
    what rliable draws from numpy's global state when that is seeded with ``seed``) and the
    same ``PERCENTILES``, so the same intervals bit for bit (tested), computed for all draws at
    once: rliable's loop of one IQM per draw took about 2.5 s a call.
    """
    draws = np.random.RandomState(seed)
    out = {}
    for name, x in _finite(scores).items():
        runs, tasks = x.shape
        pick = draws.choice(runs, (reps, runs, tasks), replace=True)
        boot = x[pick, np.arange(tasks)]  # (reps, runs, tasks)
        boot_iqm = iqm(boot.reshape(reps, -1), axis=1)
        mean = boot.mean(axis=1).mean(axis=1)
        out[name] = {
            "iqm": _percentile_interval(float(iqm(x)), boot_iqm),
            "mean": _percentile_interval(float(np.mean(np.mean(x, axis=0))), mean),
        }
    return out


def improvement(x: np.ndarray, y: np.ndarray, reps: int = DEFAULT_REPS, seed: int = 0) -> Interval:
    """P(X > Y): the probability that a run of X on a random task beats a run of Y (ties count
    half), with its 95 % CI.

    The statistic is rliable's ``metrics.probability_of_improvement`` (per task the
    Mann-Whitney U of X against Y over ``n * m``, averaged over tasks) and its interval the
    percentile bootstrap of rliable's ``StratifiedIndependentBootstrap`` (the runs of X and of Y
    resampled independently within each task), computed for all ``reps`` draws at once with
    numpy: rliable's loop of one SciPy test per task and draw took about a minute for a report.
    The draws are not rliable's, so the bounds agree with it to within bootstrap noise (tested).
    """
    x, y = _finite1(x), _finite1(y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"X and Y must have the same tasks, got {x.shape[1]} and {y.shape[1]}")
    rng = np.random.default_rng(seed)
    xb = _resample_runs(x, reps, rng)
    yb = _resample_runs(y, reps, rng)
    point = float(_p_improvement(x[None], y[None])[0])
    return _percentile_interval(point, _p_improvement(xb, yb))


def _p_improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 over the run pairs of each task, averaged over tasks, for stacks
    ``(draws, n, tasks)`` and ``(draws, m, tasks)``."""
    a, b = x[:, :, None, :], y[:, None, :, :]
    per_task = (a > b).mean(axis=(1, 2)) + 0.5 * (a == b).mean(axis=(1, 2))
    return per_task.mean(axis=1)


def _resample_runs(x: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """``reps`` stratified bootstrap draws of ``(runs, tasks)`` scores: the runs resampled with
    replacement within each task, shaped ``(reps, runs, tasks)``."""
    runs, tasks = x.shape
    pick = rng.integers(0, runs, size=(reps, runs, tasks))
    return np.take_along_axis(x[None], pick, axis=1)


def _percentile_interval(point: float, boot: np.ndarray) -> Interval:
    """``point`` with the ``PERCENTILES`` of its bootstrap draws ``boot``."""
    low, high = np.percentile(boot, PERCENTILES)
    return Interval(point, float(low), float(high))


def mean_difference(x: np.ndarray, y: np.ndarray, reps: int = DEFAULT_REPS, seed: int = 0):
    """mean(X) - mean(Y) over runs and tasks, with its 95 % stratified-bootstrap CI: the runs
    of X and of Y resampled independently, task by task.

    rliable's ``library.get_interval_estimates`` with its ``StratifiedIndependentBootstrap``,
    numpy's global state seeded with ``seed``, written with numpy: the same draws (per draw,
    the run indices of X and then those of Y, from a ``RandomState`` seeded with ``seed``, as
    rliable's ``np.random.choice`` takes them from the seeded global state) and the same
    ``PERCENTILES``, so the same interval bit for bit (tested). rliable's loop took about 0.3 s
    a call, and a report makes one per training map and one overall.
    """
    x, y = _finite1(x), _finite1(y)
    draws = np.random.RandomState(seed)
    # equal shapes: one call draws the same numbers in the same order as the loop, and takes
    # 13 against 67 ms for (10, 6) scores (timeit)
    if x.shape == y.shape:
        pick = draws.randint(0, len(x), (reps, 2, *x.shape))
        pick_x, pick_y = pick[:, 0], pick[:, 1]
    else:
        pick_x = np.empty((reps, *x.shape), dtype=np.int64)
        pick_y = np.empty((reps, *y.shape), dtype=np.int64)
        for r in range(reps):
            pick_x[r] = draws.randint(0, len(x), x.shape)
            pick_y[r] = draws.randint(0, len(y), y.shape)
    mean_x = np.take_along_axis(x[None], pick_x, axis=1).mean(axis=(1, 2))
    mean_y = np.take_along_axis(y[None], pick_y, axis=1).mean(axis=(1, 2))
    return _percentile_interval(float(np.mean(x) - np.mean(y)), mean_x - mean_y)


def performance_profile(scores: dict[str, np.ndarray], thresholds: np.ndarray,
                        reps: int = DEFAULT_REPS, seed: int = 0):  # fmt: skip
    """For each learner, the fraction of runs (over all tasks) whose score exceeds each
    threshold, with 95 % CIs: ``{learner: (fractions, lower, upper)}``.

    rliable's score distribution (``library.create_performance_profile`` with
    ``use_score_distribution``: the fraction of all runs x tasks above tau) with the percentile
    bootstrap of its ``StratifiedBootstrap`` (runs resampled within each task), every threshold
    and draw computed at once with numpy; the draws are not rliable's (bounds equal within
    bootstrap noise, tested).
    """
    taus = np.asarray(thresholds, dtype=float)
    rng = np.random.default_rng(seed)
    out = {}
    for name, x in _finite(scores).items():
        boot = _resample_runs(x, reps, rng).reshape(reps, -1)  # (reps, runs x tasks)
        fractions = (x.reshape(-1)[None, :] > taus[:, None]).mean(axis=1)
        drawn = np.stack([(boot > tau).mean(axis=1) for tau in taus])  # (taus, reps)
        low, high = np.percentile(drawn, PERCENTILES, axis=1)
        out[name] = (fractions, low, high)
    return out


def verdict(diff: Interval, a: str, b: str, where: str, budget: str) -> str:
    """The sentence a difference of means supports: a winner only when the interval excludes 0.

    ``diff`` is mean(a) - mean(b)."""
    if diff.low > 0:
        return f"{a} is better than {b} {where} ({diff.fmt(3)} score difference, 95 % CI)."
    if diff.high < 0:
        flipped = Interval(-diff.value, -diff.high, -diff.low)
        return f"{b} is better than {a} {where} ({flipped.fmt(3)} score difference, 95 % CI)."
    return (
        f"{a} and {b} are not distinguishable {where} at {budget} (score difference "
        f"{diff.fmt(3)}, 95 % CI, includes 0)."
    )


def _finite(scores: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: _finite1(v) for k, v in scores.items()}


def _finite1(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if not np.all(np.isfinite(x)):
        raise ValueError("scores must be finite: a run without a result cannot be aggregated")
    return x


def iqm_intervals(scores: np.ndarray, reps: int = DEFAULT_REPS, seed: int = 0) -> list[Interval]:
    """The IQM of each of several ``(runs, tasks)`` score arrays, stacked as ``(points, runs,
    tasks)``, with 95 % stratified-percentile-bootstrap CIs: what ``aggregates`` gives for its
    IQM (runs resampled with replacement within each task, ``iqm`` of all runs x tasks),
    computed for every point at once with numpy (for curves: one call instead of one rliable
    call per point; the bootstrap draws are not rliable's, so the bounds agree with it to
    within bootstrap noise).
    """
    x = np.asarray(scores, dtype=float)
    if x.ndim != 3 or not np.all(np.isfinite(x)) or x.shape[1] < 1:
        raise ValueError(f"scores must be finite and shaped (points, runs, tasks), got {x.shape}")
    points, runs, tasks = x.shape
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, runs, size=(reps, runs, tasks))  # the same draws for every point
    resampled = np.take_along_axis(x[:, None, :, :], pick[None, :, :, :], axis=2)
    boot = iqm(resampled.reshape(points, reps, runs * tasks), axis=2)
    point = iqm(x.reshape(points, runs * tasks), axis=1)
    low, high = np.percentile(boot, PERCENTILES, axis=1)
    return [Interval(float(p), float(lo), float(hi)) for p, lo, hi in zip(point, low, high)]
