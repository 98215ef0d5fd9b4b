from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.image import imread

from neatlite import visualize
from neatlite.visualize import (
    PlotError,
    draw_net,
    layered_positions,
    plot_species,
    plot_species_fitness,
    plot_stats,
)


@pytest.fixture
def hand_config(make_hand_config):
    """A config of 2 inputs and 1 output."""
    return make_hand_config(2, 1)


@pytest.fixture
def sample_genome(make_hand_genome):
    """Two hidden nodes, a disabled connection, and hidden node 4 dangling."""
    links = [(-1, 3, 1.5), (-2, 3, -0.7), (3, 0, 2.0), (-1, 0, -1.0, False), (-2, 4, 0.3)]
    return make_hand_genome(1, hidden=[3, 4], links=links)


def read_png(path):
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    return image[..., :3]


def fraction(image, predicate):
    return float(np.mean(predicate(image[..., 0], image[..., 1], image[..., 2])))


def greenish(r, g, b):
    return (g > r + 0.2) & (g > b + 0.2)


def reddish(r, g, b):
    return (r > g + 0.3) & (r > b + 0.3)


@pytest.mark.slow
def test_draw_net_writes_a_png_with_both_edge_colours(tmp_path, hand_config, sample_genome):
    path = draw_net(hand_config, sample_genome, tmp_path / "net.png", node_names={-1: "x1"})
    image = read_png(path)
    assert fraction(image, greenish) > 0.001
    assert fraction(image, reddish) > 0.001
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


@pytest.mark.slow
def test_hiding_disabled_edges_and_pruning_change_the_picture(tmp_path, hand_config, sample_genome):
    full = read_png(draw_net(hand_config, sample_genome, tmp_path / "full.png"))
    no_disabled = read_png(
        draw_net(hand_config, sample_genome, tmp_path / "a.png", show_disabled=False)
    )
    pruned = read_png(draw_net(hand_config, sample_genome, tmp_path / "b.png", prune_unused=True))
    assert full.shape != no_disabled.shape or not np.array_equal(full, no_disabled)
    assert full.shape != pruned.shape or not np.array_equal(full, pruned)
    # the only negative enabled edge is -2 -> 3, the disabled -1 -> 0 is red too
    assert fraction(no_disabled, reddish) < fraction(full, reddish)


def test_layered_positions_put_every_edge_left_to_right():
    edges = [(-1, 3), (3, 5), (5, 0), (-2, 0), (-2, 4), (4, 0)]
    pos = layered_positions([-1, -2], [0], [3, 4, 5], edges)
    assert pos[-1][0] == pos[-2][0] == 0.0
    assert pos[3][0] == 1.0 and pos[4][0] == 1.0 and pos[5][0] == 2.0
    assert pos[0][0] == 3.0
    for a, b in edges:
        assert pos[a][0] < pos[b][0]
    assert all(0.0 < y < 1.0 for _, y in pos.values())


def fake_statistics(generations=12):
    sizes = [[50, 50]] + [[40, 30, 30]] * 5 + [[0, 60, 20, 20]] * (generations - 6)
    return SimpleNamespace(
        get_best_fitness=lambda: [1.0 + 0.25 * g for g in range(generations)],
        get_fitness_mean=lambda: [0.5 + 0.1 * g for g in range(generations)],
        get_fitness_stdev=lambda: [0.2] * generations,
        get_species_sizes=lambda: sizes,
        get_species_fitness=lambda: [
            [1.0 + g if size else np.nan for size in row] + [np.nan] * (4 - len(row))
            for g, row in enumerate(sizes)
        ],
        species_fitness_func="max",
    )


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plot functions hand to ``save_figure``, in order."""
    figures = []
    original = visualize.save_figure

    def keep(fig, filename):
        figures.append(fig)
        return original(fig, filename)

    monkeypatch.setattr(visualize, "save_figure", keep)
    return figures


@pytest.mark.parametrize("ylog", [False, True])
@pytest.mark.slow
def test_plot_stats_draws_best_and_mean(tmp_path, ylog):
    image = read_png(plot_stats(fake_statistics(), tmp_path / "stats.png", ylog=ylog))
    assert fraction(image, reddish) > 0.001  # the best curve
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 20


@pytest.mark.slow
def test_plot_species_draws_a_stack(tmp_path):
    image = read_png(plot_species(fake_statistics(), tmp_path / "species.png"))
    coloured = fraction(
        image,
        lambda r, g, b: (np.maximum(r, np.maximum(g, b)) - np.minimum(r, np.minimum(g, b))) > 0.2,
    )
    assert coloured > 0.2  # the stack fills most of the axes


def test_svg_format_follows_the_extension(tmp_path):
    path = plot_species(fake_statistics(), tmp_path / "species.svg")
    assert path.read_text().lstrip().startswith("<?xml")


def test_empty_statistics_and_missing_extension_are_clear_errors(tmp_path):
    with pytest.raises(PlotError, match="no generation"):
        plot_stats(fake_statistics(0), tmp_path / "x.png")
    with pytest.raises(PlotError, match="extension"):
        plot_species(fake_statistics(), tmp_path / "species")


@pytest.mark.slow
def test_a_recurrent_genome_can_still_be_drawn(tmp_path, make_hand_config, make_hand_genome):
    genome = make_hand_genome(
        1, hidden=[3, 4], links=[(-1, 3, 1.0), (3, 4, 1.0), (4, 3, -1.0)] + [(4, 0, 1.0)]
    )
    pos = layered_positions([-1, -2], [0], [3, 4], list(genome.connections))
    assert 0.0 < pos[3][0] < pos[0][0] and 0.0 < pos[4][0] < pos[0][0]
    read_png(draw_net(make_hand_config(2, 1, feed_forward=False), genome, tmp_path / "rnn.png"))


@pytest.mark.slow
def test_plot_species_fitness_draws_each_species_over_the_generations_it_lived(tmp_path, drawn):
    read_png(plot_species_fitness(fake_statistics(), tmp_path / "species_fitness.png"))
    (ax,) = drawn[0].axes
    assert ax.get_xlabel() == "generation"
    assert ax.get_ylabel() == "species fitness (max of members)"
    lines = ax.get_lines()
    assert len(lines) == 4  # one per species
    lived = [np.flatnonzero(np.isfinite(line.get_ydata())).tolist() for line in lines]
    assert lived == [list(range(6)), list(range(12)), list(range(1, 12)), list(range(6, 12))]


@pytest.mark.slow
def test_plot_stats_draws_the_curves_asked_for(tmp_path, drawn):
    plot_stats(fake_statistics(), tmp_path / "best.png", curves=("best",), title="Best")
    plot_stats(fake_statistics(), tmp_path / "mean.png", curves=("mean",))
    labels = [[line.get_label() for line in fig.axes[0].get_lines()] for fig in drawn]
    assert labels == [["best"], ["mean"]]
    assert drawn[0].axes[0].get_title() == "Best"
    with pytest.raises(PlotError, match="curves"):
        plot_stats(fake_statistics(), tmp_path / "x.png", curves=("worst",))


@pytest.mark.slow
def test_a_restored_statistics_reporter_plots_like_the_live_one(tmp_path, drawn, xor_eval_genomes):
    from neatlite.config import Config, GenomeSection, NeatSection
    from neatlite.population import Population
    from neatlite.reporting import StatisticsReporter

    config = Config(neat=NeatSection(pop_size=20, fitness_threshold=1e9),
                    genome=GenomeSection(num_inputs=2, num_outputs=1))  # fmt: skip
    live = StatisticsReporter()
    pop = Population(config, seed=3)
    pop.add_reporter(live)
    pop.run(xor_eval_genomes, 3)
    restored = StatisticsReporter.from_dict(live.to_dict())
    for stats in (live, restored):
        for plot in (plot_stats, plot_species, plot_species_fitness):
            plot(stats, tmp_path / "figure.png")
    for before, after in zip(drawn[:3], drawn[3:], strict=True):
        for a, b in zip(before.axes[0].get_lines(), after.axes[0].get_lines(), strict=True):
            assert np.array_equal(a.get_xydata(), b.get_xydata(), equal_nan=True)
