"""One NEAT generation (evaluate, reproduce, speciate) timed from the same checkpoint, many times.

Comparing two versions of neatlite by whole runs mixes their cost with their luck: another
random stream evolves other networks. Restoring one checkpoint and timing one generation from
it gives both versions the same input. Make the checkpoint once, then time each version on it
(run from that version's checkout)::

    python benchmarks/bench_generation.py --make /tmp/gen.ck     # XOR, pop 150, 40 generations
    python benchmarks/bench_generation.py --checkpoint /tmp/gen.ck --repeats 40

Reported: the minimum and the median CPU time of one generation, in milliseconds.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "examples"))

from xor import CONFIG_PATH, eval_genomes_batched  # noqa: E402

from neatlite.checkpoint import restore_checkpoint, save_checkpoint  # noqa: E402
from neatlite.config import Config  # noqa: E402
from neatlite.population import Population  # noqa: E402


def make_checkpoint(path: str, seed: int, generations: int) -> None:
    """Run XOR (``examples/xor_config.ini``, no early stop) and save the state at the end."""
    config = Config.from_file(CONFIG_PATH).replace(neat={"no_fitness_termination": True})
    population = Population(config, seed=seed)
    population.run(eval_genomes_batched, generations)
    save_checkpoint(population, path)


def time_generation(path: str, repeats: int) -> list[float]:
    """CPU seconds of one generation, each from a fresh restore of ``path``."""
    times = []
    for _ in range(repeats):
        population = restore_checkpoint(path)
        start = time.process_time()
        population.run(eval_genomes_batched, 1)
        times.append(time.process_time() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--make", metavar="PATH", help="write the checkpoint to PATH and stop")
    parser.add_argument("--checkpoint", metavar="PATH", help="time generations from PATH")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--generations", type=int, default=40, help="before the checkpoint")
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args()
    if args.make:
        make_checkpoint(args.make, args.seed, args.generations)
        print(f"wrote {args.make}")
        return
    if not args.checkpoint:
        parser.error("give --make PATH or --checkpoint PATH")
    times = time_generation(args.checkpoint, args.repeats)
    print(
        f"one generation from {args.checkpoint}, CPU ms over {args.repeats}: "
        f"min {min(times) * 1e3:.2f}, median {statistics.median(times) * 1e3:.2f}"
    )


if __name__ == "__main__":
    main()
