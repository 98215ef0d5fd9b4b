"""NEAT drives the car: a whole population on ``sim.BatchRace``, networks from ``BatchNetwork``.

Each generation, every genome gets one car; all cars start together from the track's start pose
and drive until they crash or ``max_steps`` pass. At every step each network reads its car's five
radars and the car takes the action of the network's largest output (argmax, as in the pygame
tutorial the study's simulator comes from).

Inputs: the radar distance in px divided by 30 and truncated, ``int(d / 30)`` (0..10), the
tutorial's encoding.

Fitness (pluggable, ``FITNESS_FUNCTIONS``): the study's eq. (2) multiplies distance and speed
and scales by 10^-6. We read it, as the tutorial's loop does with its own reward, as a per-step
increment added while the car is alive: fitness += distance_so_far * speed * 1e-6. A car that
lives longer and drives faster scores more; a crash stops the sum.

Implements: the study, NEAT "Fitness" eq. (2) and the NEAT evaluation loop.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from neatlite.nn import BatchNetwork
from sim import BatchRace

INPUT_SCALE = 30.0


def network_inputs(obs: np.ndarray) -> np.ndarray:
    """The tutorial's radar encoding: ``int(d / 30)``, so 0..10 for a 300 px radar."""
    return np.floor(obs / INPUT_SCALE)


def study_fitness(distance: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Per-step fitness increment of the study's eq. (2): distance x speed x 10^-6."""
    return distance * speed * 1e-6


def distance_fitness(distance: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """An alternative: the distance covered this step, in units of 1000 px."""
    return speed / 1000.0


FITNESS_FUNCTIONS: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "study": study_fitness,
    "distance": distance_fitness,
}


def fitness_function(name: str) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The per-step fitness increment called ``name`` in ``FITNESS_FUNCTIONS``.

    Raises:
        ValueError: ``name`` is not a known fitness (the message lists the known ones).
    """
    if name not in FITNESS_FUNCTIONS:
        raise ValueError(f"unknown fitness {name!r}; known: {', '.join(FITNESS_FUNCTIONS)}")
    return FITNESS_FUNCTIONS[name]


@dataclass
class GenerationDrive:
    """What one generation's drive measured."""

    env_steps: int
    max_laps: int
    first_lap_step: int | None  # env steps into this generation when a car first lapped
    best_distance: float
    steps: int


@dataclass
class NeatDriver:
    """The NEAT fitness function for one track, in neat-python's ``eval_genomes`` form.

    Call it as ``driver(genomes, config)``; it sets every ``genome.fitness`` and appends a
    ``GenerationDrive`` to ``self.generations``. With ``step_allowance`` set, the drive also
    stops (for all cars at the same step) once that many environment steps are spent, so that a
    step budget is kept to within one step of the population.
    """

    track: object
    max_steps: int = 2000
    fitness: str = "study"
    step_allowance: int | None = None
    generations: list[GenerationDrive] = field(default_factory=list)
    _envs: dict[int, BatchRace] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        fitness_function(self.fitness)

    def env(self, n_cars: int) -> BatchRace:
        if n_cars not in self._envs:
            self._envs[n_cars] = BatchRace(self.track, n_cars, max_steps=self.max_steps)
        return self._envs[n_cars]

    def __call__(self, genomes, config) -> None:
        fitness, drive = self.drive(genomes, config)
        for (_, genome), value in zip(genomes, fitness.tolist()):
            genome.fitness = value
        self.generations.append(drive)

    def drive(self, genomes, config) -> tuple[np.ndarray, GenerationDrive]:
        """Drive one car per genome until all crash or time runs out."""
        increment = fitness_function(self.fitness)
        networks = BatchNetwork.create(genomes, config)
        env = self.env(len(genomes))
        obs, _ = env.reset()
        fitness = np.zeros(len(genomes))
        env_steps, first_lap, t = 0, None, 0
        info = {"laps": np.zeros(1, dtype=int), "distance": np.zeros(1)}
        allowance = self.step_allowance
        while t < self.max_steps and env.alive.any():
            if allowance is not None and env_steps >= allowance:
                break
            alive = env.alive.copy()
            actions = np.argmax(networks.activate(network_inputs(obs)), axis=1)
            obs, _, _, _, info = env.step(actions)
            env_steps += int(alive.sum())
            fitness += np.where(alive, increment(info["distance"], info["speed"]), 0.0)
            if first_lap is None and info["laps"].max() > 0:
                first_lap = env_steps
            t += 1
        drive = GenerationDrive(
            env_steps=env_steps,
            max_laps=int(info["laps"].max()),
            first_lap_step=first_lap,
            best_distance=float(info["distance"].max()),
            steps=t,
        )
        return fitness, drive


def genome_policy(genome, config):
    """A one-car policy ``obs -> action`` from a genome (for testing and playing)."""
    networks = BatchNetwork.create([genome], config)

    def act(obs: np.ndarray) -> int:
        return int(np.argmax(networks.activate(network_inputs(np.asarray(obs))[None, :])[0]))

    return act
