"""Which map aspects separate the learners: each learner's score against each aspect, with a
fitted trend and bootstrap confidence intervals.

For one aspect (say track width) and one learner, every run contributes a point: x the aspect's
value on the track it trained on, y its test score there. A straight line is fitted to these
points by least squares; its slope says how the score changes with the aspect. The slope's 95 %
confidence interval comes from a bootstrap that resamples the seeds *within each track* (a
track keeps its number of runs, so every aspect value stays in every replicate), with an
explicitly seeded ``numpy.random.Generator``. The two learners' slopes are bootstrapped
independently in the same replicate, which gives the interval of their difference: an aspect
*separates* the learners when that interval excludes 0 (one learner's score depends on the
aspect more than the other's), following the report's rule of claiming a difference only when
its interval excludes zero (``study.stats.verdict``).

Which tracks enter an aspect's trend: on the ``aspects`` set (``sim.trackgen.aspects``), the
base track and the two tracks that vary that aspect (each track's JSON says which, under
``generator.family``), so the other four aspects are held; on any other set (the bundled maps,
the challenge tracks) every training track, at its measured aspects, where the aspects vary
together and a slope mixes the effects of all of them (the sentences say so).

Implements: the statistics-and-report issue, "each learner's score against each aspect: a
scatter plus a fitted trend, with CIs; say which aspects separate the learners".
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.track import ASPECT_KEYS
from sim.trackgen.aspects import ASPECT_UNITS
from study.stats import DEFAULT_REPS, PERCENTILES, Interval

ASPECTS = ASPECT_KEYS
"""The study's five map aspects."""
UNITS = ASPECT_UNITS
"""Each aspect's unit (px, count, deg per 100 px)."""
LEARNERS = ("neat", "qlearn")
LABEL = {"neat": "NEAT", "qlearn": "Q-learning"}
MIN_SEEDS = 3
"""Fewer runs per track than this give no interval worth stating (as in ``study.report``)."""


@dataclass(frozen=True)
class TrackInfo:
    """What the analysis needs to know about a track: its aspects and, for a track of the
    ``aspects`` family, the aspect it varies (``None`` for the family's base track)."""

    aspects: dict[str, float]
    family: str | None = None
    varied: str | None = None


@dataclass(frozen=True)
class Trend:
    """One learner's score against one aspect.

    Attributes:
        x: the aspect's value of each run's track.
        y: each run's test score on that track.
        tracks: each run's track.
        slope: the least-squares slope (score per unit of the aspect) with its 95 % CI.
        intercept: the fitted line's score at x = 0.
        boot: the bootstrap replicates' (slope, intercept) pairs, shape (reps, 2).
    """

    x: np.ndarray
    y: np.ndarray
    tracks: tuple[str, ...]
    slope: Interval
    intercept: float
    boot: np.ndarray

    def band(self, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The fitted line at ``xs`` and its pointwise 95 % bootstrap band (low, high)."""
        lines = self.boot[:, :1] * xs[None, :] + self.boot[:, 1:]
        low, high = np.percentile(lines, PERCENTILES, axis=0)
        return self.slope.value * xs + self.intercept, low, high

    def track_means(self) -> dict[str, tuple[float, float]]:
        """Per track: (aspect value, mean score over its runs)."""
        out = {}
        for name in dict.fromkeys(self.tracks):
            pick = np.array([t == name for t in self.tracks])
            out[name] = (float(self.x[pick][0]), float(self.y[pick].mean()))
        return out


@dataclass(frozen=True)
class AspectComparison:
    """Both learners' trends against one aspect, and the difference of their slopes.

    Attributes:
        aspect: the aspect (a key of ``UNITS``).
        held: True when the other four aspects are held (the ``aspects`` family's tracks).
        values: each track's value of the aspect.
        trends: learner -> ``Trend``.
        difference: slope(NEAT) - slope(Q-learning), with its 95 % CI.
        seeds: the fewest runs any (learner, track) has.
    """

    aspect: str
    held: bool
    values: dict[str, float]
    trends: dict[str, Trend]
    difference: Interval

    @property
    def span(self) -> float:
        """The range of the aspect's values: the slopes are stated per this much."""
        return max(self.values.values()) - min(self.values.values())

    @property
    def seeds(self) -> int:
        return min(
            sum(1 for t in trend.tracks if t == name)
            for trend in self.trends.values()
            for name in self.values
        )


def track_info(name: str) -> TrackInfo:
    """A shipped track's (or a track file's) aspects, as ``sim.load_track`` reports them
    (stated in its JSON, else measured), and its family record, read from the JSON."""
    import sim
    from sim.track import resolve_track_json

    aspects = {k: float(v) for k, v in sim.load_track(name).aspects.items()}
    document = json.loads(resolve_track_json(name).read_text(encoding="utf-8"))
    family = (document.get("generator") or {}).get("family") or {}
    return TrackInfo(aspects, family.get("name"), family.get("varied"))


def known_track_infos(names: list[str]) -> dict[str, TrackInfo]:
    """``track_info`` of each track that can be loaded; the others (a track file moved away
    since the comparison ran) are left out of the trends."""
    import sim

    infos = {}
    for name in names:
        try:
            infos[name] = track_info(name)
        except (sim.TrackError, OSError):
            continue
    return infos


def run_scores(results: list[dict[str, Any]]) -> dict[str, dict[str, list[float]]]:
    """``{learner: {track: [score of each run trained on it]}}`` from a comparison's results:
    a run's score on each of its training tracks (``result["tracks"]``, which
    ``study.report.with_track_summaries`` fills from ``test_episodes.csv`` for old results;
    for a run on one track, its ``"test"`` summary), in the order the runs come."""
    scores: dict[str, dict[str, list[float]]] = {learner: {} for learner in LEARNERS}
    for r in results:
        train = r.get("train", [r["map"]])
        per_track = r.get("tracks") or ({train[0]: r["test"]} if len(train) == 1 else {})
        for name, summary in per_track.items():
            scores[r["learner"]].setdefault(name, []).append(float(summary["mean_score"]))
    return scores


def tracks_for(aspect: str, infos: dict[str, TrackInfo]) -> list[str]:
    """The tracks of an aspect's trend: of the ``aspects`` family, its base and the tracks
    varying ``aspect``; any other track, at its measured value."""
    return [
        name
        for name, info in infos.items()
        if info.family != "aspects" or info.varied in (None, aspect)
    ]


def fit_line(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares slope and intercept of y against x (x must take two or more values)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx = x - x.mean()
    slope = float(dx @ (y - y.mean()) / (dx @ dx))
    return slope, float(y.mean() - slope * x.mean())


def bootstrap_lines(
    groups: list[np.ndarray], values: list[float], rng: np.random.Generator, reps: int
) -> np.ndarray:
    """(slope, intercept) of ``reps`` bootstrap replicates: each track's scores (``groups``)
    resampled with replacement, as many as it has, the line refitted.

    Implements: a stratified bootstrap (strata = tracks), so that every aspect value keeps its
    runs in every replicate.
    """
    x = np.concatenate([np.full(len(g), v) for g, v in zip(groups, values, strict=True)])
    dx = x - x.mean()
    picks = [rng.integers(0, len(g), size=(reps, len(g))) for g in groups]
    y = np.concatenate([g[p] for g, p in zip(groups, picks, strict=True)], axis=1)
    slopes = (y - y.mean(axis=1, keepdims=True)) @ dx / (dx @ dx)
    return np.column_stack([slopes, y.mean(axis=1) - slopes * x.mean()])


def _interval(point: float, replicates: np.ndarray) -> Interval:
    low, high = np.percentile(replicates, PERCENTILES)
    return Interval(point, float(low), float(high))


def compare_aspect(
    aspect: str,
    scores: dict[str, dict[str, list[float]]],
    infos: dict[str, TrackInfo],
    reps: int = DEFAULT_REPS,
    seed: int = 0,
) -> AspectComparison | None:
    """Both learners' trends against ``aspect``, or None when the tracks both learners ran on
    take fewer than two values of it (no slope can be fitted)."""
    names = [n for n in tracks_for(aspect, infos) if all(scores[k].get(n) for k in LEARNERS)]
    values = {n: infos[n].aspects[aspect] for n in names}
    if len(set(values.values())) < 2:
        return None
    rng = np.random.default_rng([seed, ASPECTS.index(aspect)])
    trends = {}
    for learner in LEARNERS:
        groups = [np.asarray(scores[learner][n], dtype=float) for n in names]
        x = np.concatenate([np.full(len(g), values[n]) for g, n in zip(groups, names)])
        y = np.concatenate(groups)
        slope, intercept = fit_line(x, y)
        boot = bootstrap_lines(groups, [values[n] for n in names], rng, reps)
        tracks = tuple(n for g, n in zip(groups, names) for _ in g)
        trends[learner] = Trend(x, y, tracks, _interval(slope, boot[:, 0]), intercept, boot)
    diff = trends["neat"].boot[:, 0] - trends["qlearn"].boot[:, 0]
    point = trends["neat"].slope.value - trends["qlearn"].slope.value
    held = all(infos[n].family == "aspects" for n in names)
    return AspectComparison(aspect, held, values, trends, _interval(point, diff))


def compare_aspects(
    results: list[dict[str, Any]],
    infos: dict[str, TrackInfo] | None = None,
    reps: int = DEFAULT_REPS,
    seed: int = 0,
) -> list[AspectComparison]:
    """Every aspect's comparison that can be fitted, from a comparison's results; ``infos``
    (track -> ``TrackInfo``) defaults to the runs' training tracks as shipped
    (``track_info``)."""
    scores = run_scores(results)
    if infos is None:
        trained = dict.fromkeys(n for per in scores.values() for n in per)
        infos = known_track_infos(list(trained))
    found = (compare_aspect(a, scores, infos, reps, seed) for a in ASPECTS)
    return [c for c in found if c is not None]


def aspect_name(aspect: str) -> str:
    """``"track_width"`` -> ``"track width"``."""
    return aspect.replace("_", " ")


SUBJECT = {
    "total_distance": "total distance",
    "straight_sections": "the number of straight sections",
    "turn_sections": "the number of turn sections",
    "turn_sharpness": "turn sharpness",
    "track_width": "track width",
}
"""Each aspect as the subject of a sentence."""


def value_range(comp: AspectComparison) -> str:
    """``"from 80 to 160 px"`` (counts without a unit)."""
    low, high = min(comp.values.values()), max(comp.values.values())
    unit = "" if UNITS[comp.aspect] == "count" else f" {UNITS[comp.aspect]}"
    return f"from {low:g} to {high:g}{unit}"


def separation_sentence(comp: AspectComparison, min_seeds: int = MIN_SEEDS) -> str:
    """One sentence: whether ``comp.aspect`` separates the learners, i.e. whether the 95 % CI
    of the difference of their slopes excludes 0. The slopes are stated as the change of score
    across the aspect's tested range."""
    name = SUBJECT[comp.aspect][0].upper() + SUBJECT[comp.aspect][1:]
    span = comp.span
    across = value_range(comp)
    where = (
        "with the other four aspects held"
        if comp.held
        else "across tracks whose other aspects vary too, so the slope mixes their effects"
    )
    if comp.seeds < min_seeds:
        return (
            f"{name}: with {comp.seeds} run(s) per track no interval is stated (at least "
            f"{min_seeds} are needed); score change {across}: NEAT "
            f"{comp.trends['neat'].slope.value * span:+.3f}, Q-learning "
            f"{comp.trends['qlearn'].slope.value * span:+.3f} ({where})."
        )
    neat, q = (comp.trends[k].slope for k in LEARNERS)
    d = comp.difference
    scaled = [Interval(i.value * span, i.low * span, i.high * span) for i in (neat, q, d)]
    changes = (
        f"score change {across}: NEAT {scaled[0].fmt(3)}, Q-learning {scaled[1].fmt(3)}, "
        f"difference {scaled[2].fmt(3)} (95 % bootstrap CIs, seeds resampled within tracks; "
        f"{where})"
    )
    if d.excludes(0.0):
        steeper = "NEAT" if d.value > 0 else "Q-learning"
        return (
            f"{name} separates the learners: {steeper}'s score rises more (or falls less) "
            f"with it; {changes}."
        )
    return f"{name} does not separate the learners (the difference's CI includes 0); {changes}."


def separation_summary(
    comparisons: list[AspectComparison], min_seeds: int = MIN_SEEDS
) -> list[str]:
    """The conclusion's sentence: which aspects separate the learners (none stated when no
    aspect has ``min_seeds`` runs per track)."""
    stated = [c for c in comparisons if c.seeds >= min_seeds]
    if not stated:
        return []
    separating = [aspect_name(c.aspect) for c in stated if c.difference.excludes(0.0)]
    how = (
        "one aspect varied at a time"
        if all(c.held for c in stated)
        else "aspects as measured, varying together"
    )
    return [
        "Aspects that separate the learners (the 95 % CI of the difference of their score "
        f"slopes excludes 0; {how}): "
        + (", ".join(separating) if separating else "none")
        + f", of the {len(stated)} tested."
    ]


def aspect_lines(comparisons: list[AspectComparison], min_seeds: int = MIN_SEEDS) -> list[str]:
    """The sentences of the report's "Aspects" section: one per aspect, then which separate."""
    lines = [separation_sentence(c, min_seeds) for c in comparisons]
    return lines + separation_summary(comparisons, min_seeds)
