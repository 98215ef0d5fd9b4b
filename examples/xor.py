"""Evolve a network that computes XOR, with neatlite.

    python examples/xor.py [--seed 0] [--generations 300] [--batched] [--quiet] [--draw DIR]

The fitness of a genome is ``4 - sum of squared errors`` over the four XOR cases, so a perfect
network scores 4; the config (``xor_config.ini`` next to this file, neat-python's format) stops
the run at 3.9. The script prints the winner and its four outputs, and exits with status 1 if
no genome reached the threshold within the generation budget.

``--batched`` evaluates the whole population with one ``BatchNetwork`` instead of one
``FeedForwardNetwork`` per genome; both give exactly the same fitnesses, hence the same run.

Implements: the XOR experiment of Stanley & Miikkulainen (2002), sec. 4.2 (with the
parameter settings of sec. 4.1).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from neatlite.config import Config  # noqa: E402
from neatlite.nn import BatchNetwork, FeedForwardNetwork  # noqa: E402
from neatlite.population import Population  # noqa: E402
from neatlite.reporting import StatisticsReporter, StdOutReporter  # noqa: E402

CONFIG_PATH = Path(__file__).with_name("xor_config.ini")
XOR_INPUTS = [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
XOR_OUTPUTS = [0.0, 1.0, 1.0, 0.0]


def xor_fitness(genome, config) -> float:
    """4 minus the squared error of the genome's network over the four XOR cases."""
    network = FeedForwardNetwork.create(genome, config)
    fitness = 4.0
    for inputs, expected in zip(XOR_INPUTS, XOR_OUTPUTS, strict=True):
        fitness -= (network.activate(inputs)[0] - expected) ** 2
    return fitness


def eval_genomes(genomes, config) -> None:
    """The neat-python style fitness function: one network per genome."""
    for _, genome in genomes:
        genome.fitness = xor_fitness(genome, config)


def eval_genomes_batched(genomes, config) -> None:
    """The same fitness for the whole population at once, with a BatchNetwork.

    The errors are subtracted case by case in the same order as :func:`xor_fitness`, so the
    fitnesses are bit-for-bit the same.
    """
    batch = BatchNetwork.create(genomes, config)
    fitness = np.full(len(genomes), 4.0)
    for inputs, expected in zip(XOR_INPUTS, XOR_OUTPUTS, strict=True):
        fitness -= (batch.activate(inputs)[:, 0] - expected) ** 2
    for (_, genome), value in zip(genomes, fitness.tolist(), strict=True):
        genome.fitness = value


def run(config: Config, seed: int, generations: int, batched=False, reporters=()):
    """Run NEAT on XOR; return ``(winner, population)``."""
    population = Population(config, seed=seed)
    for reporter in reporters:
        population.add_reporter(reporter)
    winner = population.run(eval_genomes_batched if batched else eval_genomes, generations)
    return winner, population


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Evolve XOR with neatlite.")
    parser.add_argument("--seed", type=int, default=0, help="seed of the run's generator")
    parser.add_argument("--generations", type=int, default=300, help="generation budget")
    parser.add_argument("--config", type=Path, default=CONFIG_PATH, help="neat-python INI file")
    parser.add_argument("--batched", action="store_true", help="evaluate with BatchNetwork")
    parser.add_argument("--quiet", action="store_true", help="no per-generation report")
    parser.add_argument("--draw", type=Path, help="write net.png, fitness.png, species.png here")
    args = parser.parse_args(argv)

    config = Config.from_file(args.config)
    stats = StatisticsReporter()
    reporters = [stats] if args.quiet else [stats, StdOutReporter(False)]
    winner, _ = run(config, args.seed, args.generations, args.batched, reporters)

    print(f"\nBest genome after {len(stats.most_fit_genomes)} generations:\n{winner}")
    network = FeedForwardNetwork.create(winner, config)
    for inputs, expected in zip(XOR_INPUTS, XOR_OUTPUTS, strict=True):
        output = network.activate(inputs)[0]
        print(f"  input {inputs}, expected {expected:.0f}, got {output:.4f}")
    if args.draw:
        from neatlite import visualize

        names = {-1: "A", -2: "B", 0: "A xor B"}
        visualize.draw_net(config, winner, args.draw / "net.png", node_names=names)
        visualize.plot_stats(stats, args.draw / "fitness.png")
        visualize.plot_species(stats, args.draw / "species.png")
        print(f"figures written to {args.draw}")
    solved = winner.fitness >= config.neat.fitness_threshold
    print(f"{'solved' if solved else 'NOT solved'}: fitness {winner.fitness:.4f}")
    return 0 if solved else 1


if __name__ == "__main__":
    sys.exit(main())
