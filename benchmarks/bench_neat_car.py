"""neatlite against neat-python 2.0 on the study's car task: the same simulator, the same INI
file, each library with its natural evaluator, side by side in one run.

Both libraries read ``study/presets/neat_paper.ini`` unchanged (Table II: population 200) and
evolve drivers for ``map1_loop`` with the study's fitness (eq. 2, ``study.neat_fitness``), the
radars encoded as ``int(d / 30)``, the argmax output as the action, at most 2000 steps. Both
step the same ``sim.BatchRace``, running cars only (``step_running``):

* neatlite: ``study.neat_fitness.NeatDriver``, the population's networks in one
  ``BatchNetwork`` (``LiveNetworks``);
* neat-python: one ``neat.nn.FeedForwardNetwork`` per genome, activated car by car each step,
  as its users write it (the pygame tutorial's loop).

The two evolve different populations (each has its own random stream), so generations can
differ in length: the table gives seconds per generation (whole ``Population.run``, with
reproduction and speciation) and the cost per car-step (one step of one running car), and the
ratios neat-python / neatlite of both.

Usage:  python benchmarks/bench_neat_car.py [--generations 3] [--seed 0] [--map map1_loop]
neat-python (the ``bench`` extra) is imported here only: never by neatlite.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import neat  # noqa: E402
import numpy as np  # noqa: E402

import sim  # noqa: E402
from neatlite import Config, Population  # noqa: E402
from study.neat_fitness import NeatDriver, network_inputs, study_fitness  # noqa: E402

INI = Path(__file__).resolve().parent.parent / "study" / "presets" / "neat_paper.ini"
MAX_STEPS = 2000


class NeatPythonDriver:
    """neat-python's ``eval_genomes`` for the car: a ``FeedForwardNetwork`` per genome, the
    cars stepped together on one ``BatchRace``; the same fitness as ``NeatDriver``."""

    def __init__(self, track, max_steps: int = MAX_STEPS):
        self.track, self.max_steps = track, max_steps
        self.env_steps = 0
        self._env = None

    def __call__(self, genomes, config) -> None:
        nets = [neat.nn.FeedForwardNetwork.create(g, config) for _, g in genomes]
        if self._env is None or self._env.n_cars != len(genomes):
            self._env = sim.BatchRace(self.track, len(genomes), max_steps=self.max_steps)
        env = self._env
        env.reset()
        fitness = np.zeros(len(genomes))
        t = 0
        while t < self.max_steps and env.running_index.size:
            running = env.running_index
            inputs = network_inputs(env.radars[running]).tolist()
            actions = [int(np.argmax(nets[i].activate(x))) for i, x in zip(running, inputs)]
            env.step_running(np.array(actions, dtype=np.int64))
            fitness[running] += study_fitness(env.distance[running], env.speed[running])
            self.env_steps += running.size
            t += 1
        for (_, genome), value in zip(genomes, fitness.tolist()):
            genome.fitness = value


def time_neatlite(track, generations: int, seed: int) -> tuple[float, float, int]:
    config = Config.from_file(INI)
    driver = NeatDriver(track, max_steps=MAX_STEPS)
    driver.env(config.neat.pop_size)  # build the tables before timing
    population = Population(config, seed=seed)
    wall, cpu = time.perf_counter(), time.process_time()
    population.run(driver, generations)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return wall, cpu, sum(g.env_steps for g in driver.generations)


def time_neat_python(track, generations: int, seed: int) -> tuple[float, float, int]:
    config = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, str(INI))  # fmt: skip
    driver = NeatPythonDriver(track)
    population = neat.Population(config, seed=seed)
    wall, cpu = time.perf_counter(), time.process_time()
    population.run(driver, generations)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return wall, cpu, driver.env_steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--map", default="map1_loop")
    args = parser.parse_args()
    track = sim.load_track(args.map)
    sim.BatchRace(track, 1)  # tables built or loaded before timing
    rows = {
        "neat-python": time_neat_python(track, args.generations, args.seed),
        "neatlite": time_neatlite(track, args.generations, args.seed),
    }
    print(f"\n{args.map}, {INI.name}, {args.generations} generations, seed {args.seed}")
    print(f"{'library':12s} {'s/gen wall':>11s} {'s/gen cpu':>10s} {'car-steps':>11s} "
          f"{'us/car-step cpu':>16s}")  # fmt: skip
    per_step = {}
    for name, (wall, cpu, steps) in rows.items():
        per_step[name] = cpu / steps * 1e6
        print(f"{name:12s} {wall / args.generations:11.2f} {cpu / args.generations:10.2f} "
              f"{steps:11,d} {per_step[name]:16.2f}")  # fmt: skip
    (pw, pc, _), (lw, lc, _) = rows["neat-python"], rows["neatlite"]
    print(f"neat-python / neatlite: {pc / lc:.1f}x CPU per generation ({pw / lw:.1f}x wall), "
          f"{per_step['neat-python'] / per_step['neatlite']:.1f}x CPU per car-step")  # fmt: skip


if __name__ == "__main__":
    main()
