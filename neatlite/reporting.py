"""Reporters: hooks the Population calls during a run, and the two standard ones.

Hooks (all optional, all no-ops in ``BaseReporter``), in the order a generation calls them:
``start_generation(generation)``, ``post_evaluate(config, population, species_set, best)``,
``found_solution(config, generation, best)`` or ``species_stagnant(sid, species)`` /
``post_reproduction(config, population, species_set)`` / ``complete_extinction()``, then
``end_generation(config, population, species_set)``; ``info(message)`` any time.
``bind(population)`` is called once by ``Population.add_reporter`` (the Checkpointer needs it).

Implements: neat-python's reporter interface (names and call order), statistics for the
study's figures.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import statistics
import time

from neatlite.fileio import atomic_write_text
from neatlite.stagnation import SPECIES_FITNESS


class BaseReporter:
    """A reporter that does nothing; subclass it and override the hooks you need.

    Implements: neat-python's reporter hooks.
    """

    def bind(self, population) -> None:
        pass

    def start_generation(self, generation: int) -> None:
        pass

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        pass

    def post_reproduction(self, config, population, species_set) -> None:
        pass

    def complete_extinction(self) -> None:
        pass

    def found_solution(self, config, generation: int, best) -> None:
        pass

    def species_stagnant(self, sid: int, species) -> None:
        pass

    def end_generation(self, config, population, species_set) -> None:
        pass

    def info(self, msg: str) -> None:
        pass


_HOOKS = (
    "start_generation",
    "post_evaluate",
    "post_reproduction",
    "complete_extinction",
    "found_solution",
    "species_stagnant",
    "end_generation",
    "info",
)


class ReporterSet:
    """Forwards every hook call to each added reporter, in the order they were added.

    Implements: neat-python's reporter fan-out.
    """

    def __init__(self) -> None:
        self.reporters: list = []

    def add(self, reporter) -> None:
        self.reporters.append(reporter)

    def remove(self, reporter) -> None:
        self.reporters.remove(reporter)

    def __getattr__(self, name: str):
        if name not in _HOOKS:
            raise AttributeError(name)

        def call(*args):
            for r in self.reporters:
                hook = getattr(r, name, None)
                if hook is not None:
                    hook(*args)

        return call


class StdOutReporter(BaseReporter):
    """Prints generation, best/mean/stdev fitness, species count and sizes, seconds per gen.

    Args:
        show_species_detail: also print one line per species (id, age, size, fitness,
            adjusted fitness, stagnation).

    Implements: neat-python's StdOutReporter output (generation, fitness, species, timing).
    """

    def __init__(self, show_species_detail: bool = False) -> None:
        self.show_species_detail = show_species_detail
        self.generation = 0
        self.start = 0.0
        self.times: list[float] = []

    def start_generation(self, generation: int) -> None:
        self.generation = generation
        print(f"\n ****** Running generation {generation} ****** \n")
        self.start = time.perf_counter()

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        fits = [g.fitness for g in population.values()]
        mean = statistics.fmean(fits)
        stdev = statistics.pstdev(fits)
        sid = species_set.genome_to_species.get(best_genome.key, "?")
        print(f"Population's average fitness: {mean:3.5f} stdev: {stdev:3.5f}")
        n, c = best_genome.size()
        print(
            f"Best fitness: {best_genome.fitness:3.5f} - size: ({n}, {c}) - species {sid} "
            f"- id {best_genome.key}"
        )

    def end_generation(self, config, population, species_set) -> None:
        sizes = [len(s.members) for s in species_set.species.values()]
        print(f"Population of {len(population)} members in {len(sizes)} species: {sizes}")
        if self.show_species_detail:
            print("   ID   age  size   fitness   adj fit  stag")
            for sid, s in species_set.species.items():
                age = self.generation - s.created
                fit = "--" if s.fitness is None else f"{s.fitness:.3f}"
                adj = "--" if s.adjusted_fitness is None else f"{s.adjusted_fitness:.3f}"
                stag = self.generation - s.last_improved
                print(f"  {sid:>3} {age:>5} {len(s.members):>5} {fit:>9} {adj:>9} {stag:>5}")
        elapsed = time.perf_counter() - self.start
        self.times = (self.times + [elapsed])[-10:]
        print(f"Generation time: {elapsed:.4f} sec (average {statistics.fmean(self.times):.4f})")

    def found_solution(self, config, generation: int, best) -> None:
        n, c = best.size()
        print(
            f"\nBest individual in generation {generation} meets fitness threshold - "
            f"complexity: ({n}, {c})"
        )

    def species_stagnant(self, sid: int, species) -> None:
        print(f"\nSpecies {sid} with {len(species.members)} members is stagnated: removing it")

    def complete_extinction(self) -> None:
        print("All species extinct.")

    def info(self, msg: str) -> None:
        print(msg)


class StatisticsReporter(BaseReporter):
    """Collects per-generation statistics: the data behind the study's figures.

    A species' fitness is the one NEAT itself uses for that species: the config's
    ``[DefaultStagnation] species_fitness_func`` (max, min, mean or median) of its members'
    fitnesses, as ``neatlite.stagnation.update_stagnation`` computes it (the study's Table II
    sets ``max``: a species is as fit as its best driver). neat-python's reporter always takes
    the mean; with its default ``species_fitness_func = mean`` the two agree.

    Attributes:
        most_fit_genomes: a copy of the best genome of each generation.
        generation_statistics: per generation, ``{species id: {genome id: fitness}}``.
        species_fitness_func: the ``species_fitness_func`` of the run's config (recorded at
            the first ``post_evaluate``; ``"mean"`` before it).

    Implements: the per-generation statistics behind the study's fitness and species figures;
    species fitness as in Stanley & Miikkulainen (2002), sec. 4.1, with neat-python's
    species_fitness_func.
    """

    def __init__(self) -> None:
        self.most_fit_genomes: list = []
        self.generation_statistics: list[dict[int, dict[int, float]]] = []
        self.species_fitness_func = "mean"

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        self.species_fitness_func = config.stagnation.species_fitness_func
        self.most_fit_genomes.append(best_genome.copy())
        self.generation_statistics.append(
            {
                sid: {gid: g.fitness for gid, g in s.members.items()}
                for sid, s in species_set.species.items()
            }
        )

    def _fitness_lists(self) -> list[list[float]]:
        return [[f for m in gen.values() for f in m.values()] for gen in self.generation_statistics]

    def get_fitness_mean(self) -> list[float]:
        return [statistics.fmean(f) for f in self._fitness_lists()]

    def get_fitness_stdev(self) -> list[float]:
        return [statistics.pstdev(f) for f in self._fitness_lists()]

    def get_fitness_median(self) -> list[float]:
        return [statistics.median(f) for f in self._fitness_lists()]

    def get_best_fitness(self) -> list[float]:
        return [g.fitness for g in self.most_fit_genomes]

    def best_genome(self):
        """The best genome seen in any generation."""
        return max(self.most_fit_genomes, key=lambda g: g.fitness)

    def best_genomes(self, n: int) -> list:
        return sorted(self.most_fit_genomes, key=lambda g: g.fitness, reverse=True)[:n]

    def _species_ids(self) -> list[int]:
        return sorted({sid for gen in self.generation_statistics for sid in gen})

    def get_species_sizes(self) -> list[list[int]]:
        """Per generation, the size of every species ever seen (0 when absent)."""
        ids = self._species_ids()
        return [[len(gen.get(sid, {})) for sid in ids] for gen in self.generation_statistics]

    def get_species_fitness(self, null_value: float = math.nan) -> list[list[float]]:
        """Per generation, each species' fitness: ``species_fitness_func`` of its members'
        fitnesses (``null_value`` when absent)."""
        ids, func = self._species_ids(), SPECIES_FITNESS[self.species_fitness_func]
        return [
            [float(func(list(gen[sid].values()))) if sid in gen else null_value for sid in ids]
            for gen in self.generation_statistics
        ]

    def to_dict(self) -> dict:
        """Everything as plain data (JSON-ready; absent species fitness is ``None``)."""
        return {
            "generation": list(range(len(self.generation_statistics))),
            "best_fitness": self.get_best_fitness(),
            "mean_fitness": self.get_fitness_mean(),
            "stdev_fitness": self.get_fitness_stdev(),
            "species_ids": self._species_ids(),
            "species_sizes": self.get_species_sizes(),
            "species_fitness": [
                [None if math.isnan(v) else v for v in row] for row in self.get_species_fitness()
            ],
        }

    def save_json(self, path: str | os.PathLike) -> None:
        """Write ``to_dict()`` as JSON, atomically."""
        atomic_write_text(os.fspath(path), json.dumps(self.to_dict(), indent=1) + "\n")

    def save_genome_fitness(self, path: str | os.PathLike = "fitness_history.csv") -> None:
        """CSV: generation, best, mean, stdev fitness."""
        rows = zip(
            self.get_best_fitness(), self.get_fitness_mean(), self.get_fitness_stdev(), strict=True
        )
        _write_csv(
            path, ["generation", "best", "mean", "stdev"], [[i, *row] for i, row in enumerate(rows)]
        )

    def save_species_count(self, path: str | os.PathLike = "speciation.csv") -> None:
        """CSV: generation, then the size of each species (one column per species id)."""
        header = ["generation"] + [f"species_{sid}" for sid in self._species_ids()]
        _write_csv(path, header, [[i, *r] for i, r in enumerate(self.get_species_sizes())])

    def save_species_fitness(self, path: str | os.PathLike = "species_fitness.csv") -> None:
        """CSV: generation, then each species' fitness (``get_species_fitness``; empty when
        absent)."""
        header = ["generation"] + [f"species_{sid}" for sid in self._species_ids()]
        rows = [
            [i] + ["" if math.isnan(v) else v for v in r]
            for i, r in enumerate(self.get_species_fitness())
        ]
        _write_csv(path, header, rows)

    def save(self, prefix: str = "") -> None:
        """All three CSV files, with an optional path prefix."""
        self.save_genome_fitness(f"{prefix}fitness_history.csv")
        self.save_species_count(f"{prefix}speciation.csv")
        self.save_species_fitness(f"{prefix}species_fitness.csv")


def _write_csv(path, header: list, rows: list) -> None:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    atomic_write_text(os.fspath(path), buf.getvalue())
