"""Pictures of genomes and runs, drawn with matplotlib only (no graphviz needed).

* :func:`draw_net`: a genome's network, inputs on the left, outputs on the right, hidden nodes
  in between at their depth; edge width grows with ``|weight|``, green for positive and red
  for negative weights, disabled connections dashed.
* :func:`plot_stats`: best and mean fitness per generation, with a band of ±1 standard
  deviation around the mean (or any of the three alone).
* :func:`plot_species`: a stackplot of species sizes per generation.
* :func:`plot_species_fitness`: each species' fitness over the generations it lived.

The statistics object is a :class:`neatlite.reporting.StatisticsReporter`, live or restored by
``StatisticsReporter.from_dict`` (or anything with ``get_best_fitness()``,
``get_fitness_mean()``, ``get_fitness_stdev()``, ``get_species_sizes()`` and
``get_species_fitness()``; ``get_generations()`` and ``species_fitness_func`` are used when
present). Figures are built with ``matplotlib.figure.Figure`` (never ``pyplot``), so drawing
works headless and leaves no global state; files are written atomically.
"""

from __future__ import annotations

import io
from collections import defaultdict
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch

from neatlite.fileio import atomic_write_bytes
from neatlite.graphs import required_for_output

POSITIVE, NEGATIVE = "#2a9d3f", "#d62828"
NODE_COLOURS = {"input": "#d9d9d9", "hidden": "#ffffff", "output": "#9ecae1"}


class PlotError(ValueError):
    """There is nothing to plot (no generations recorded), or the file name is unusable."""


def save_figure(fig: Figure, filename) -> Path:
    """Write ``fig`` to ``filename`` atomically (through ``neatlite.fileio.atomic_write_bytes``).

    The format comes from the file's extension (png, svg, pdf, ...).

    Implements: the project's atomic-write rule (temporary file in the same directory).
    """
    path = Path(filename)
    fmt = path.suffix.lstrip(".").lower()
    if not fmt:
        raise PlotError(f"{path}: give the file an extension (.png, .svg, .pdf) for its format")
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, bbox_inches="tight")
    atomic_write_bytes(str(path), buffer.getvalue())  # creates a missing folder
    return path


def _shown_nodes_and_edges(config, genome, show_disabled: bool, prune_unused: bool):
    gc = config.genome_config
    edges = [cg for cg in genome.connections.values() if cg.enabled or show_disabled]
    hidden = [k for k in genome.nodes if k not in set(gc.output_keys)]
    if prune_unused:
        enabled = [cg.key for cg in genome.connections.values() if cg.enabled]
        keep = required_for_output(gc.input_keys, gc.output_keys, enabled)
        hidden = [k for k in hidden if k in keep]
        edges = [cg for cg in edges if cg.key[1] in keep]
    shown = set(gc.input_keys) | set(gc.output_keys) | set(hidden)
    edges = [cg for cg in edges if cg.key[0] in shown and cg.key[1] in shown]
    return sorted(hidden), edges


def layered_positions(
    input_keys, output_keys, hidden_keys, edges
) -> dict[int, tuple[float, float]]:
    """Place nodes in columns: inputs at x = 0, outputs in the last column, hidden nodes at
    their longest-path depth from the inputs; each column is spread evenly in y.

    Args:
        input_keys: the input nodes (the first column).
        output_keys: the output nodes (the last column).
        hidden_keys: the hidden nodes (the columns between, by depth).
        edges: ``(in, out)`` pairs used for the depths (a cycle, impossible in a feed-forward
            genome, is tolerated: its nodes go to the deepest hidden column).

    Returns:
        key -> (x, y), with y in [0, 1].

    Implements: a layered (Sugiyama-style) drawing of the NEAT phenotype's DAG.
    """
    hidden = set(hidden_keys)
    targets_of, indegree = defaultdict(list), dict.fromkeys(hidden, 0)
    for a, b in edges:
        if b in hidden and (a in hidden or a in input_keys):
            targets_of[a].append(b)
            if a in hidden:
                indegree[b] += 1
    depth = {key: 1 for key in hidden}
    ready = [key for key in hidden if indegree[key] == 0]
    while ready:
        node = ready.pop()
        for target in targets_of[node]:
            depth[target] = max(depth[target], depth[node] + 1)
            indegree[target] -= 1
            if indegree[target] == 0:
                ready.append(target)
    deepest = max(depth.values(), default=0)
    for key in hidden:
        if indegree[key] > 0:
            depth[key] = deepest
    columns: dict[int, list[int]] = defaultdict(list)
    columns[0] = list(input_keys)
    for key in sorted(hidden):
        columns[depth[key]].append(key)
    columns[deepest + 1] = list(output_keys)
    positions = {}
    for x, keys in columns.items():
        for i, key in enumerate(keys):
            positions[key] = (float(x), 1.0 - (i + 1) / (len(keys) + 1))  # first on top
    return positions


def _draw_edges(ax, positions, edges) -> None:
    largest = max((abs(c.weight) for c in edges), default=1.0) or 1.0
    for cg in edges:
        ax.add_patch(
            FancyArrowPatch(
                positions[cg.key[0]],
                positions[cg.key[1]],
                arrowstyle="-|>",
                mutation_scale=12,
                linewidth=0.6 + 3.4 * abs(cg.weight) / largest,
                color=POSITIVE if cg.weight >= 0 else NEGATIVE,
                linestyle="-" if cg.enabled else "--",
                alpha=1.0 if cg.enabled else 0.45,
                shrinkA=14,
                shrinkB=14,
                zorder=1,
            )
        )


def _draw_nodes(ax, positions, gc, names) -> None:
    for key, (x, y) in positions.items():
        kind = "input" if key in gc.input_keys else "output" if key in gc.output_keys else "hidden"
        marker = "s" if kind == "input" else "o"
        ax.scatter([x], [y], s=900, c=NODE_COLOURS[kind], edgecolors="black", marker=marker)
        label = str(names.get(key, key))
        ax.annotate(label, (x, y), ha="center", va="center", fontsize=8, zorder=3)


def draw_net(
    config,
    genome,
    filename,
    node_names: dict[int, str] | None = None,
    show_disabled: bool = True,
    prune_unused: bool = False,
) -> Path:
    """Draw a genome's network to an image file.

    Args:
        config: a config with ``genome_config.input_keys`` and ``.output_keys``.
        genome: the genome (``.nodes``, ``.connections``).
        filename: where to write; the extension chooses the format.
        node_names: optional labels, e.g. ``{-1: "radar -90", 0: "steer"}``.
        show_disabled: also draw disabled connections (dashed).
        prune_unused: leave out hidden nodes no output depends on.

    Returns:
        The path written.

    Implements: a drawing of the NEAT genotype/phenotype of Stanley & Miikkulainen (2002),
    Fig. 2 (disabled genes shown, but distinguished).
    """
    gc = config.genome_config
    hidden, edges = _shown_nodes_and_edges(config, genome, show_disabled, prune_unused)
    positions = layered_positions(gc.input_keys, gc.output_keys, hidden, [c.key for c in edges])
    columns = max(x for x, _ in positions.values()) + 1
    rows = max(len(gc.input_keys), len(gc.output_keys), len(hidden), 2)
    fig = Figure(figsize=(2.0 + 1.6 * columns, 1.0 + 0.7 * rows))
    ax = fig.add_subplot()
    _draw_edges(ax, positions, edges)
    _draw_nodes(ax, positions, gc, node_names or {})
    ax.set_xlim(-0.5, columns - 0.5)
    ax.set_ylim(0.0, 1.0)
    ax.set_axis_off()
    ax.set_title(f"genome {getattr(genome, 'key', '')}: green +, red -, dashed = disabled")
    return save_figure(fig, filename)


def _generation_axis(statistics) -> np.ndarray:
    """The generation numbers to plot against (positions 0, 1, ... for an object without
    ``get_generations()``)."""
    count = len(statistics.get_best_fitness())
    if count == 0:
        raise PlotError("the statistics hold no generation yet; run the population first")
    numbers = getattr(statistics, "get_generations", None)
    return np.array(numbers() if numbers is not None else range(count), dtype=float)


FITNESS_CURVES = ("best", "mean", "stdev")
"""What ``plot_stats`` can draw: best fitness, mean fitness, and the mean ± 1 sd band."""


def plot_stats(
    statistics,
    filename,
    ylog: bool = False,
    curves: tuple[str, ...] = FITNESS_CURVES,
    title: str = "Population fitness per generation",
) -> Path:
    """Plot best and mean fitness per generation, and mean ± 1 standard deviation.

    Args:
        statistics: a StatisticsReporter (see the module docstring).
        filename: where to write; the extension chooses the format.
        ylog: use a symmetric-log y axis (fitness can be negative).
        curves: which of ``FITNESS_CURVES`` to draw (the study draws best alone, best and
            mean, and mean alone).
        title: the figure's title.

    Returns:
        The path written.

    Raises:
        PlotError: no generation recorded, or ``curves`` names none or an unknown one.

    Implements: the fitness curves of a NEAT run (best, mean and spread per generation), the
    study's best, best-and-mean and mean fitness figures.
    """
    unknown = set(curves) - set(FITNESS_CURVES)
    if unknown or not curves:
        raise PlotError(f"curves {list(curves)}: choose one or more of {list(FITNESS_CURVES)}")
    generations = _generation_axis(statistics)
    fig = Figure(figsize=(8, 5))
    ax = fig.add_subplot()
    mean = np.array(statistics.get_fitness_mean(), dtype=float)
    if "stdev" in curves:
        stdev = np.array(statistics.get_fitness_stdev(), dtype=float)
        ax.fill_between(
            generations,
            mean - stdev,
            mean + stdev,
            color="tab:blue",
            alpha=0.2,
            label="mean ± 1 sd",
        )
    if "mean" in curves:
        ax.plot(generations, mean, color="tab:blue", label="mean")
    if "best" in curves:
        best = np.array(statistics.get_best_fitness(), dtype=float)
        ax.plot(generations, best, color="tab:red", label="best")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    if ylog:
        ax.set_yscale("symlog")
    return save_figure(fig, filename)


def plot_species(statistics, filename, title: str = "Speciation") -> Path:
    """Stackplot of the size of every species per generation (0 where it does not exist).

    Args:
        statistics: a StatisticsReporter (see the module docstring).
        filename: where to write; the extension chooses the format.
        title: the figure's title.

    Returns:
        The path written.

    Implements: the usual picture of NEAT speciation (sec. 3.3 of Stanley & Miikkulainen
    2002): species sizes stacked over generations; the study's species diversity figure.
    """
    sizes = statistics.get_species_sizes()
    if not sizes:
        raise PlotError("the statistics hold no generation yet; run the population first")
    generations = _generation_axis(statistics)
    width = max(len(row) for row in sizes)
    table = np.array([list(row) + [0] * (width - len(row)) for row in sizes], dtype=float)
    fig = Figure(figsize=(8, 5))
    ax = fig.add_subplot()
    ax.stackplot(generations, table.T)
    ax.set_xlabel("generation")
    ax.set_ylabel("genomes per species")
    ax.set_title(title)
    ax.set_xlim(generations[0], max(generations[-1], generations[0] + 1))
    return save_figure(fig, filename)


def plot_species_fitness(statistics, filename, title: str = "Species fitness") -> Path:
    """One line per species: its fitness in each generation it lived.

    A species' fitness is ``statistics.get_species_fitness()`` (the run's
    ``species_fitness_func`` of its members' fitnesses, named on the y axis); a species is
    drawn only over the generations it existed in, with a dot per generation so that one
    that lived a single generation shows too.

    Args:
        statistics: a StatisticsReporter (see the module docstring).
        filename: where to write; the extension chooses the format.
        title: the figure's title.

    Returns:
        The path written.

    Implements: species fitness over generations, with species as in sec. 3.3 and species
    fitness as in sec. 4.1 of Stanley & Miikkulainen (2002); the study's species fitness
    figure.
    """
    generations = _generation_axis(statistics)
    table = np.array(statistics.get_species_fitness(), dtype=float)
    func = getattr(statistics, "species_fitness_func", "mean")
    fig = Figure(figsize=(8, 5))
    ax = fig.add_subplot()
    for column in table.T:  # NaN (absent) leaves a gap: a line spans the generations it lived
        ax.plot(generations, column, linewidth=1, marker=".", markersize=3)
    ax.set_xlabel("generation")
    ax.set_ylabel(f"species fitness ({func} of members)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return save_figure(fig, filename)
