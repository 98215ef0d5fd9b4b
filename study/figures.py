"""The study's figures, drawn with matplotlib from the records each run writes.

NEAT: best fitness, best and mean fitness, mean fitness, species fitness, and species diversity
(a stackplot of species sizes) over generations, plus a drawing of the best network.
The Q-learning figures are drawn by ``qlearn.plots`` (``History.plot_training`` and
``History.plot_inference``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from study.runs import write_atomic


def save_figure(fig, path: Path) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return write_atomic(path, buf.getvalue())


def _series(records, key):
    return [r["generation"] for r in records], [r[key] for r in records]


def neat_figures(records: list[dict], out: Path, yardstick: float | None = None) -> list[Path]:
    """The five NEAT figures of the study, as PNGs in ``out``."""
    if not records:
        return []
    paths = []
    gens, best = _series(records, "best_fitness")
    _, mean = _series(records, "mean_fitness")
    for name, curves, title in (
        ("fitness_best.png", [("best", best)], "Best fitness"),
        ("fitness_best_mean.png", [("best", best), ("mean", mean)], "Best and mean fitness"),
        ("fitness_mean.png", [("mean", mean)], "Mean fitness"),
    ):
        fig, ax = plt.subplots(figsize=(6, 3.6))
        for label, ys in curves:
            ax.plot(gens, ys, label=label)
        ax.set(xlabel="generation", ylabel="fitness", title=title)
        ax.legend() if len(curves) > 1 else None
        ax.grid(alpha=0.3)
        paths.append(save_figure(fig, out / name))
    if any("validation_score" in r for r in records):
        paths.append(validation_curve(records, out / "validation_score.png", yardstick))
    paths.append(_species_fitness(records, out / "species_fitness.png"))
    paths.append(_species_sizes(records, out / "species_diversity.png"))
    return paths


def validation_curve(records, path: Path, yardstick: float | None = None, title: str = "") -> Path:
    """Each generation champion's test score on the held-out validation poses (the measure of
    ``study.measures``), with the ceiling (1) and, if given, the wall follower's score."""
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


def _species_ids(records) -> list[str]:
    ids = {sid for r in records for sid in r["species_sizes"]}
    return sorted(ids, key=int)


def _species_fitness(records, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for sid in _species_ids(records):
        gens = [r["generation"] for r in records if sid in r["species_fitness"]]
        ys = [r["species_fitness"][sid] for r in records if sid in r["species_fitness"]]
        ax.plot(gens, ys, linewidth=1)
    ax.set(xlabel="generation", ylabel="best fitness in species", title="Species fitness")
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def _species_sizes(records, path: Path) -> Path:
    ids = _species_ids(records)
    gens = [r["generation"] for r in records]
    sizes = [[r["species_sizes"].get(sid, 0) for r in records] for sid in ids]
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.stackplot(gens, sizes)
    ax.set(xlabel="generation", ylabel="genomes", title="Species diversity (size per species)")
    return save_figure(fig, path)


def draw_network(config, genome, path: Path) -> Path:
    """The best genome's network, drawn by ``neatlite.visualize`` (matplotlib, no graphviz)."""
    from neatlite import visualize

    names = {-1: "r-90", -2: "r-45", -3: "r0", -4: "r+45", -5: "r+90"}
    names.update({i: n for i, n in enumerate(["up", "left", "right", "down", "L+up", "R+up"])})
    visualize.draw_net(config, genome, str(path), node_names=names)
    return path
