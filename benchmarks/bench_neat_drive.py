"""A NEAT run's drive with and without the compiled loop of known steps, side by side in one
process: ``study.neat_fitness.NeatDriver(compiled=False)`` (the Python loop, the reference)
against ``compiled=True`` (``study.neat_drive_kernel``), alternating, on the same seed.

Usage:
    python benchmarks/bench_neat_drive.py [--map map1_loop] [--generations 100] [--repeats 2]

Each row is one ``Population.run`` of the paper config (Table II, 200 genomes) for
``--generations`` generations, so reproduction and speciation are in both; the two must drive
the same environment steps (the script checks). Wall and CPU time of the process.
"""

from __future__ import annotations

import argparse
import statistics
import time

import sim
from neatlite import Population
from study.neat_drive_kernel import AVAILABLE
from study.neat_fitness import NeatDriver
from study.presets import preset_neat_config


def one_run(track, generations: int, seed: int, compiled: bool) -> tuple[float, float, int]:
    """(wall s, CPU s, env steps) of one run."""
    config = preset_neat_config("paper")
    driver = NeatDriver(track, compiled=compiled)
    population = Population(config, seed=seed)
    wall, cpu = time.perf_counter(), time.process_time()
    population.run(driver, generations)
    steps = sum(g.env_steps for g in driver.generations)
    return time.perf_counter() - wall, time.process_time() - cpu, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default="map1_loop")
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if not AVAILABLE:
        raise SystemExit("numba is not installed: pip install '.[fast]'")
    track = sim.load_track(args.map)
    one_run(track, 1, args.seed, True)  # load the compiled code once, outside the timing
    times: dict[bool, list[tuple[float, float]]] = {False: [], True: []}
    steps = set()
    for r in range(args.repeats):
        for compiled in (False, True):
            wall, cpu, n = one_run(track, args.generations, args.seed, compiled)
            steps.add(n)
            times[compiled].append((wall, cpu))
            label = "compiled" if compiled else "python  "
            print(f"round {r + 1} {label}: wall {wall:7.1f} s  cpu {cpu:7.1f} s  steps {n:,}")
    medians = {c: [statistics.median(x) for x in zip(*times[c])] for c in times}
    (pw, pc), (cw, cc) = medians[False], medians[True]
    print(f"python / compiled: wall {pw / cw:.2f}x, cpu {pc / cc:.2f}x (medians)")
    print(f"same environment steps: {'yes' if len(steps) == 1 else 'NO'}")


if __name__ == "__main__":
    main()
