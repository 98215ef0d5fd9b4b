"""neatlite against neat-python 2.0 on the same XOR INI file, in one run.

Both libraries read ``examples/xor_config.ini`` unchanged and run the same seeds (neat-python
through ``neat.Population(config, seed=seed)``). Each genome is evaluated in each library's
usual way: one ``FeedForwardNetwork`` per genome, fitness ``4 - SSE`` over the four cases.
neatlite is also run with its population-wide ``BatchNetwork`` ("neatlite batched"); it
computes bit-for-bit the same fitnesses, so its runs are the same, only faster.

Reported per library: runs solved, median evaluations to solve (solved runs only), seconds
per generation (total wall time of all runs / total generations), and the ratios
neatlite / neat-python (below 1 is better for neatlite on both).

Run:  python benchmarks/bench_vs_neat_python.py [--seeds 20] [--generations 300]
neat-python is imported here only: it is a baseline, never a dependency of neatlite.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import neat

# bench_xor puts the repository root and examples/ on sys.path for the imports below.
from bench_xor import CountingEvaluator, Trial, neatlite_trial, print_table, summarise
from xor import CONFIG_PATH, XOR_INPUTS, XOR_OUTPUTS

from neatlite.config import Config


def neat_python_eval_genomes(genomes, config) -> None:
    for _, genome in genomes:
        network = neat.nn.FeedForwardNetwork.create(genome, config)
        fitness = 4.0
        for inputs, expected in zip(XOR_INPUTS, XOR_OUTPUTS, strict=True):
            fitness -= (network.activate(inputs)[0] - expected) ** 2
        genome.fitness = fitness


def neat_python_trial(path: Path, seed: int, generations: int) -> Trial:
    """Run neat-python on XOR once (a total extinction counts as not solved)."""
    config = neat.Config(
        neat.DefaultGenome,
        neat.DefaultReproduction,
        neat.DefaultSpeciesSet,
        neat.DefaultStagnation,
        str(path),
    )
    counter = CountingEvaluator(neat_python_eval_genomes)
    start = time.perf_counter()
    population = neat.Population(config, seed=seed)
    try:
        winner = population.run(counter, generations)
    except neat.CompleteExtinctionException:
        winner = None
    seconds = time.perf_counter() - start
    solved = winner is not None and winner.fitness >= config.fitness_threshold
    hidden = len(winner.nodes) - config.genome_config.num_outputs if winner else 0
    return Trial(seed, solved, counter.generations, counter.evaluations, seconds, hidden)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="neatlite vs neat-python on XOR.")
    parser.add_argument("--seeds", type=int, default=20, help="runs per library, seeds 0..")
    parser.add_argument("--generations", type=int, default=300, help="budget per run")
    parser.add_argument("--config", type=Path, default=CONFIG_PATH)
    args = parser.parse_args(argv)
    config = Config.from_file(args.config)
    trials: dict[str, list[Trial]] = {"neat-python": [], "neatlite": [], "neatlite batched": []}
    for seed in range(args.seeds):
        trials["neat-python"].append(neat_python_trial(args.config, seed, args.generations))
        trials["neatlite"].append(neatlite_trial(config, seed, args.generations, False))
        trials["neatlite batched"].append(neatlite_trial(config, seed, args.generations, True))
        line = ", ".join(
            f"{name} {t[-1].evaluations if t[-1].solved else 'unsolved'}"
            for name, t in trials.items()
        )
        print(f"seed {seed:3d}: {line}", flush=True)
    summaries = {name: summarise(t) for name, t in trials.items()}
    print(
        f"\n{args.seeds} seeds, {args.config.name}, pop {config.pop_size}, "
        f"budget {args.generations} generations, neat-python {neat.__version__}"
    )
    print_table(summaries)
    base = summaries["neat-python"]
    print("\nratios neatlite / neat-python (below 1: neatlite better)")
    for name in ("neatlite", "neatlite batched"):
        s = summaries[name]
        evaluations = s["median evaluations to solve"] / base["median evaluations to solve"]
        seconds = s["seconds per generation"] / base["seconds per generation"]
        print(
            f"  {name:18s} median evaluations {evaluations:.3f}, seconds/generation {seconds:.3f}"
        )


if __name__ == "__main__":
    main()
