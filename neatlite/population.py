"""The Population: owns all run state and runs the generational loop.

Run state (never on the config): the genomes, the species set (with its threshold), the
innovation tracker (innovation numbers and node ids), the genome id counter, the generation
number, the best genome so far, and the one ``numpy.random.Generator`` every random choice goes
through. The same config and seed give the same run, bit for bit.

One generation of ``run``::

    evaluate -> check fitnesses -> (threshold reached? stop) -> reproduce -> speciate

Implements: neat-python's ``Population.run`` contract (``eval_genomes(genomes, config)`` with
``genomes`` a list of ``(genome_id, genome)``, returning the best genome), on the NEAT loop of
Stanley & Miikkulainen (2002), sec. 3.
"""

from __future__ import annotations

import math
import numbers
import statistics
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from neatlite.config import Config
from neatlite.errors import CompleteExtinctionError, FitnessError
from neatlite.genome import Genome, fitness_of
from neatlite.innovation import InnovationTracker
from neatlite.reporting import ReporterSet
from neatlite.reproduction import Reproduction
from neatlite.rng import BufferedRandom
from neatlite.species import SpeciesSet

FITNESS_CRITERIA: dict[str, Callable[[list[float]], float]] = {
    "max": max,
    "min": min,
    "mean": statistics.fmean,
}
#: ``eval_genomes(genomes, config)``: sets ``genome.fitness`` for each ``(genome_id, genome)``.
FitnessFunction = Callable[[list[tuple[int, Genome]], Config], None]


@dataclass
class PopulationState:
    """Everything a run needs to continue: what checkpoints store.

    Attributes mirror the Population's: population, species_set, generation, tracker,
    rng_state (``Generator.bit_generator.state``), next_genome_key, best_genome.

    Implements: the complete run state that checkpoints store.
    """

    population: dict[int, Genome]
    species_set: SpeciesSet
    generation: int
    tracker: InnovationTracker
    rng_state: dict[str, Any]
    next_genome_key: int
    best_genome: Genome | None


class Population:
    """A NEAT run.

    Args:
        config: the run's Config.
        seed: seed of the run's generator (an int, or a ``numpy.random.Generator`` to use
            as it is); ``None`` uses ``config.neat.seed``, and if that is also ``None``, fresh
            OS entropy (not reproducible).
        initial_state: a ``PopulationState`` to continue from (what ``restore_checkpoint``
            passes); ``seed`` is then ignored.

    Attributes:
        population: the current genomes by id.
        species: the SpeciesSet.
        generation: the number of the generation evaluated next.
        best_genome: the fittest genome seen so far (``None`` before the first evaluation).
        rng: the run's generator.
        innovation_tracker: the run's InnovationTracker.
        reporters: the ReporterSet.

    Implements: Stanley & Miikkulainen (2002), sec. 3 (the NEAT generational loop); neat-python's
    Population contract.
    """

    def __init__(
        self,
        config: Config,
        seed: int | np.random.Generator | None = None,
        initial_state: PopulationState | None = None,
    ) -> None:
        self.config = config
        self.reporters = ReporterSet()
        if initial_state is None:
            self._start_fresh(config, config.neat.seed if seed is None else seed)
        else:
            self._adopt(initial_state)

    def _start_fresh(self, config: Config, seed: int | np.random.Generator | None) -> None:
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        gc = config.genome
        self.innovation_tracker = InnovationTracker(0, gc.num_outputs + gc.num_hidden)
        self.reproduction = Reproduction(config, self.reporters)
        self.population = self.reproduction.create_new(
            config.neat.pop_size, self.rng, self.innovation_tracker
        )
        self.species = SpeciesSet(config.species_set)
        self.generation = 0
        self.best_genome: Genome | None = None
        self.species.speciate(self.population, self.generation, gc)

    def _adopt(self, state: PopulationState) -> None:
        self.seed = None
        self.rng = np.random.default_rng()
        self.rng.bit_generator.state = state.rng_state
        self.innovation_tracker = state.tracker
        self.reproduction = Reproduction(self.config, self.reporters, state.next_genome_key)
        self.population = state.population
        self.species = state.species_set
        self.generation = state.generation
        self.best_genome = state.best_genome

    def state(self) -> PopulationState:
        """The current run state (shared objects, not copies)."""
        return PopulationState(
            population=self.population,
            species_set=self.species,
            generation=self.generation,
            tracker=self.innovation_tracker,
            rng_state=dict(self.rng.bit_generator.state),
            next_genome_key=self.reproduction.next_genome_key,
            best_genome=self.best_genome,
        )

    def add_reporter(self, reporter) -> None:
        """Plug in a reporter (``StdOutReporter``, ``StatisticsReporter``, ``Checkpointer``...)."""
        if hasattr(reporter, "bind"):
            reporter.bind(self)
        self.reporters.add(reporter)

    def remove_reporter(self, reporter) -> None:
        self.reporters.remove(reporter)

    def run(self, fitness_function: FitnessFunction, n: int | None = None) -> Genome | None:
        """Run up to ``n`` generations (forever if ``None``) and return the best genome.

        The best genome is the fittest seen in any generation so far (``None`` only if no
        generation has been evaluated yet, as after ``run(f, 0)``).

        Args:
            fitness_function: ``f(genomes, config)`` that sets ``genome.fitness`` for every
                ``(genome_id, genome)`` in ``genomes``.
            n: the most generations to run in this call.

        Raises:
            FitnessError: a genome's fitness is unset or not finite after evaluation.
            CompleteExtinctionError: all species stagnated and reset_on_extinction is false.
            ValueError: ``no_fitness_termination`` without a generation limit.
        """
        if self.config.neat.no_fitness_termination and n is None:
            raise ValueError("no_fitness_termination = True needs a generation limit n")
        k = 0
        while n is None or k < n:
            k += 1
            if self._run_generation(fitness_function):
                return self.best_genome
        if self.config.neat.no_fitness_termination:
            self.reporters.found_solution(self.config, self.generation, self.best_genome)
        return self.best_genome

    def _run_generation(self, fitness_function: FitnessFunction) -> bool:
        """One generation; returns True when the fitness threshold was reached."""
        self.reporters.start_generation(self.generation)
        fitness_function(list(self.population.items()), self.config)
        best = self._check_fitnesses()
        if self.best_genome is None or fitness_of(best) > fitness_of(self.best_genome):
            self.best_genome = best.copy()
        self.reporters.post_evaluate(self.config, self.population, self.species, best)
        if not self.config.neat.no_fitness_termination:
            criterion = FITNESS_CRITERIA[self.config.neat.fitness_criterion]
            if criterion([fitness_of(g) for g in self.population.values()]) >= (
                self.config.neat.fitness_threshold
            ):
                self.reporters.found_solution(self.config, self.generation, best)
                return True
        self._next_generation()
        return False

    def _check_fitnesses(self) -> Genome:
        """Raise FitnessError for an unset or non-finite fitness; return the fittest genome
        (the first in population order on a tie)."""
        for gid, genome in self.population.items():
            f = genome.fitness
            if f is None or isinstance(f, bool) or not isinstance(f, numbers.Real):
                raise FitnessError(
                    f"genome {gid}: fitness is {f!r} after evaluation; the fitness function "
                    "must set genome.fitness to a finite number for every genome"
                )
            if not math.isfinite(f):
                raise FitnessError(f"genome {gid}: fitness is {f!r}; it must be finite")
            genome.fitness = float(f)
        return max(self.population.values(), key=fitness_of)

    def _next_generation(self) -> None:
        """Reproduce, handle extinction, speciate, advance the generation counter."""
        draws = BufferedRandom(self.rng)  # dropped after this generation's reproduction
        self.population = self.reproduction.reproduce(
            self.species, self.generation, draws, self.innovation_tracker
        )
        if not self.species.species:
            self.reporters.complete_extinction()
            if not self.config.neat.reset_on_extinction:
                raise CompleteExtinctionError(
                    f"generation {self.generation}: every species stagnated "
                    "(set reset_on_extinction = True to start afresh instead)"
                )
            self.population = self.reproduction.create_new(
                self.config.neat.pop_size, draws, self.innovation_tracker
            )
        self.reporters.post_reproduction(self.config, self.population, self.species)
        self.species.speciate(self.population, self.generation, self.config.genome)
        self.generation += 1
        self.reporters.end_generation(self.config, self.population, self.species)
