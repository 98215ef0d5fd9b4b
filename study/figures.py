"""The study's figures, drawn with matplotlib from the records each run writes.

NEAT: best fitness, best and mean fitness, mean fitness, species fitness, and species diversity
(a stackplot of species sizes) over generations, drawn by ``neatlite.visualize`` from a
``neatlite.StatisticsReporter`` restored from the run's records, plus the validation score of
each generation's champion and a drawing of the best network.
The Q-learning figures are drawn by ``qlearn.plots`` (``plot_training`` and
``plot_inference``).

pyplot is imported by the functions that draw, not with the module: a run without figures
(``--no-figures``, a comparison's workers) then never pays its import (about a second).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from neatlite.reporting import StatisticsReporter
from study.runs import write_atomic


def save_figure(fig, path: Path) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import io

    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return write_atomic(path, buf.getvalue())


NEAT_FITNESS_FIGURES = (
    ("fitness_best.png", ("best",), "Best fitness"),
    ("fitness_best_mean.png", ("best", "mean"), "Best and mean fitness"),
    ("fitness_mean.png", ("mean",), "Mean fitness"),
)
"""The study's three fitness figures: file name, ``neatlite.visualize.plot_stats`` curves,
title."""


def neat_figures(
    records: list[dict],
    out: Path,
    yardstick: float | None = None,
    species_fitness_func: str = "max",
) -> list[Path]:
    """The NEAT figures of the study, as PNGs in ``out``: best, best and mean, and mean
    fitness, the validation score (when the records have it), species fitness and species
    diversity, over every generation of ``records`` (all of a resumed run's).

    The fitness and species figures are ``neatlite.visualize``'s, drawn from a
    ``StatisticsReporter`` restored from the records (``neat_statistics``);
    ``species_fitness_func`` is the run's (Table II: max), named on the species fitness axis.

    Implements: the study's NEAT figures (best, mean and species fitness, species diversity).
    """
    from neatlite import visualize

    if not records:
        return []
    stats = neat_statistics(records, species_fitness_func)
    paths = [
        visualize.plot_stats(stats, out / name, curves=curves, title=title)
        for name, curves, title in NEAT_FITNESS_FIGURES
    ]
    if any("validation_score" in r for r in records):
        paths.append(validation_curve(records, out / "validation_score.png", yardstick))
    paths.append(visualize.plot_species_fitness(stats, out / "species_fitness.png"))
    paths.append(
        visualize.plot_species(
            stats, out / "species_diversity.png", title="Species diversity (size per species)"
        )
    )
    return paths


def neat_statistics(records: list[dict], species_fitness_func: str = "max") -> StatisticsReporter:
    """A ``neatlite.StatisticsReporter`` restored from a run's generation records (it holds no
    genomes and no median fitness: ``generations.json`` keeps neither)."""
    return StatisticsReporter.from_dict(statistics_data(records, species_fitness_func))


def statistics_data(records: list[dict], species_fitness_func: str = "max") -> dict:
    """The plain data ``StatisticsReporter.from_dict`` reads, from the records of
    ``generations.json`` (species ids there are strings; the median is not recorded)."""
    ids = sorted({int(sid) for r in records for sid in r["species_sizes"]})
    return {
        "generation": [r["generation"] for r in records],
        "best_fitness": [r["best_fitness"] for r in records],
        "mean_fitness": [r["mean_fitness"] for r in records],
        "stdev_fitness": [r["stdev_fitness"] for r in records],
        "median_fitness": [None] * len(records),
        "species_fitness_func": species_fitness_func,
        "species_ids": ids,
        "species_sizes": [[r["species_sizes"].get(str(i), 0) for i in ids] for r in records],
        "species_fitness": [[r["species_fitness"].get(str(i)) for i in ids] for r in records],
    }


def validation_curve(records, path: Path, yardstick: float | None = None, title: str = "") -> Path:
    """Each generation champion's test score on the held-out validation poses (the measure of
    ``study.measures``), with the ceiling (1) and, if given, the wall follower's score."""
    import matplotlib.pyplot as plt

    gens = [r["generation"] for r in records]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(gens, [r.get("validation_score", float("nan")) for r in records], color="tab:green",
            marker=".", label="generation champion")  # fmt: skip
    best = np.maximum.accumulate(
        np.nan_to_num([r.get("validation_score", float("nan")) for r in records], nan=-np.inf)
    )
    ax.plot(gens, best, color="tab:green", linestyle=":", label="best so far")
    ax.axhline(1.0, color="tab:red", linestyle="--", linewidth=1, label="ceiling")
    if yardstick is not None:
        ax.axhline(yardstick, color="black", linestyle="-.", linewidth=1, label="wall follower")
    ax.set(xlabel="generation", ylabel="score (progress per step / top speed)",
           title=title or "Validation score of each generation's champion")  # fmt: skip
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def draw_network(config, genome, path: Path) -> Path:
    """The best genome's network, drawn by ``neatlite.visualize`` (matplotlib, no graphviz)."""
    from neatlite import visualize

    names = {-1: "r-90", -2: "r-45", -3: "r0", -4: "r+45", -5: "r+90"}
    names.update({i: n for i, n in enumerate(["up", "left", "right", "down", "L+up", "R+up"])})
    visualize.draw_net(config, genome, str(path), node_names=names)
    return path


ASPECT_COLORS = {"neat": "tab:green", "qlearn": "tab:blue"}
"""The learners' colours, as in the report's other figures."""


def aspect_trends(comparisons, path: Path, title: str = "") -> Path:
    """One panel per aspect (``study.aspects.AspectComparison``): each learner's per-run
    scores as a light scatter, the per-track mean as markers, the least-squares trend with its
    95 % bootstrap band, and the ceiling (score 1) as a dashed line.

    Implements: the statistics-and-report issue, "each learner's score against each aspect: a
    scatter plus a fitted trend, with CIs".
    """
    import matplotlib.pyplot as plt

    from study.aspects import LABEL, UNITS, aspect_name

    count = max(1, len(comparisons))
    fig, axes = plt.subplots(1, count, figsize=(3.6 * count, 3.6), squeeze=False, sharey=True)
    lowest, highest = 0.0, 1.1
    for ax, comp in zip(axes[0], comparisons):
        xs = np.linspace(min(comp.values.values()), max(comp.values.values()), 50)
        nudge = 0.012 * comp.span  # the two learners' points side by side, not on top
        for k, (learner, trend) in enumerate(comp.trends.items()):
            color = ASPECT_COLORS[learner]
            shift = (k - 0.5) * nudge
            ax.scatter(trend.x + shift, trend.y, s=10, color=color, alpha=0.25, linewidths=0)
            means = np.array(list(trend.track_means().values()))
            ax.scatter(means[:, 0] + shift, means[:, 1], s=36, color=color, marker="D",
                       edgecolors="black", linewidths=0.5, zorder=3)  # fmt: skip
            line, low, high = trend.band(xs)
            change = trend.slope.value * comp.span
            ax.plot(xs, line, color=color, linewidth=1.5,
                    label=f"{LABEL[learner]}: {change:+.2f} from lowest to highest")  # fmt: skip
            ax.fill_between(xs, low, high, color=color, alpha=0.18, linewidth=0)
            lowest = min(lowest, float(trend.y.min()) - 0.05)
            highest = max(highest, float(trend.y.max()) + 0.05)
        ax.axhline(1.0, color="tab:red", linestyle="--", linewidth=1)
        ax.set_xlabel(f"{aspect_name(comp.aspect)} ({UNITS[comp.aspect]})")
        ax.set_title(aspect_name(comp.aspect) + ("" if comp.held else " (measured)"), fontsize=10)
        ax.legend(fontsize=7, loc="best")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("test score (1 = the ceiling)")
    axes[0][0].set_ylim(lowest, highest)
    handles = [
        plt.Line2D([], [], color="gray", marker="o", linestyle="", alpha=0.4, label="one run"),
        plt.Line2D(
            [],
            [],
            color="gray",
            marker="D",
            linestyle="",
            markeredgecolor="black",
            label="mean over a track's runs",
        ),  # fmt: skip
        plt.Line2D([], [], color="gray", label="least-squares trend, 95 % bootstrap band"),
        plt.Line2D([], [], color="tab:red", linestyle="--", label="ceiling"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8,
               bbox_to_anchor=(0.5, -0.06))  # fmt: skip
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return save_figure(fig, path)
