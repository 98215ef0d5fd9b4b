"""XOR over many seeds with neatlite: success rate and evaluations to solve.

The NEAT paper's XOR experiment (Stanley & Miikkulainen 2002, sec. 4.2, with the settings
of sec. 4.1): population 150, fitness ``4 - SSE`` over the four cases, solved at fitness
>= 3.9, at most 300 generations.
The paper solved 100 of 100 runs in 4,755 evaluations on average (32 generations). We report
the success rate, the median (and mean) evaluations to solve over the solved runs, and the
seconds per generation. An evaluation is one genome's fitness computed once, so a run that
solves in generation g (counting from 0) used 150 * (g + 1) evaluations.

Run:  python benchmarks/bench_xor.py [--seeds 100] [--first-seed 0] [--generations 300] [--batched]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "examples"))

from xor import CONFIG_PATH, eval_genomes, eval_genomes_batched  # noqa: E402

from neatlite.config import Config  # noqa: E402
from neatlite.population import Population  # noqa: E402

PAPER_MEAN_EVALUATIONS = 4755


@dataclass
class Trial:
    """One seeded run: did it solve XOR, after how many generations and evaluations."""

    seed: int
    solved: bool
    generations: int
    evaluations: int
    seconds: float
    hidden_nodes: int

    @property
    def seconds_per_generation(self) -> float:
        return self.seconds / max(self.generations, 1)


class CountingEvaluator:
    """Wraps a fitness function and counts generations and genome evaluations."""

    def __init__(self, fitness_function):
        self.fitness_function = fitness_function
        self.generations = 0
        self.evaluations = 0

    def __call__(self, genomes, config) -> None:
        self.generations += 1
        self.evaluations += len(genomes)
        self.fitness_function(genomes, config)


def neatlite_trial(config: Config, seed: int, generations: int, batched: bool) -> Trial:
    """Run neatlite on XOR once."""
    counter = CountingEvaluator(eval_genomes_batched if batched else eval_genomes)
    start = time.perf_counter()
    population = Population(config, seed=seed)
    winner = population.run(counter, generations)
    seconds = time.perf_counter() - start
    solved = winner.fitness >= config.neat.fitness_threshold
    hidden = len(winner.nodes) - config.genome_config.num_outputs
    return Trial(seed, solved, counter.generations, counter.evaluations, seconds, hidden)


def _median_or_nan(values) -> float:
    values = list(values)
    return statistics.median(values) if values else float("nan")


def _mean_or_nan(values) -> float:
    values = list(values)
    return statistics.fmean(values) if values else float("nan")


def summarise(trials: list[Trial]) -> dict[str, float]:
    """Success rate, evaluations to solve (solved runs only), time per generation."""
    solved = [t for t in trials if t.solved]
    total_generations = sum(t.generations for t in trials)
    return {
        "runs solved": len(solved),
        "runs": len(trials),
        "median evaluations to solve": _median_or_nan(t.evaluations for t in solved),
        "mean evaluations to solve": _mean_or_nan(t.evaluations for t in solved),
        "median generations to solve": _median_or_nan(t.generations for t in solved),
        "mean hidden nodes of winners": _mean_or_nan(t.hidden_nodes for t in solved),
        "seconds per generation": sum(t.seconds for t in trials) / max(total_generations, 1),
    }


def print_table(columns: dict[str, dict[str, float]]) -> None:
    """Print one row per metric and one column per summarised library."""
    names = list(columns)
    print(f"{'':32s}" + "".join(f"{name:>22s}" for name in names))
    for metric in next(iter(columns.values())):
        cells = []
        for name in names:
            value = columns[name][metric]
            cells.append(f"{value:22.5f}" if metric.startswith("seconds") else f"{value:22.1f}")
        print(f"{metric:32s}" + "".join(cells))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="XOR over many seeds with neatlite.")
    parser.add_argument("--seeds", type=int, default=100, help="runs: seeds first..first+seeds-1")
    parser.add_argument("--first-seed", type=int, default=0, help="first seed (default 0)")
    parser.add_argument("--generations", type=int, default=300, help="budget per run")
    parser.add_argument("--config", type=Path, default=CONFIG_PATH)
    parser.add_argument("--batched", action="store_true", help="evaluate with BatchNetwork")
    args = parser.parse_args(argv)
    config = Config.from_file(args.config)
    trials = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        trial = neatlite_trial(config, seed, args.generations, args.batched)
        trials.append(trial)
        status = f"solved at {trial.evaluations} evaluations" if trial.solved else "NOT solved"
        print(f"seed {seed:3d}: {status} ({trial.generations} generations, {trial.seconds:.2f} s)")
    print(f"\nconfig {args.config}, pop {config.pop_size}, budget {args.generations} generations")
    name = "neatlite" + (" (batched)" if args.batched else "")
    print_table({name: summarise(trials)})
    print(f"NEAT paper (2002): 100/100 solved, mean {PAPER_MEAN_EVALUATIONS} evaluations")


if __name__ == "__main__":
    main()
