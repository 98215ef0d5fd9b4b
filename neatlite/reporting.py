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
from dataclasses import dataclass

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


@dataclass(frozen=True)
class GenerationSummary:
    """One generation's statistics, as ``StatisticsReporter`` takes them at ``post_evaluate``.

    Attributes:
        generation: the population's generation number, as ``start_generation`` announced
            it (a reporter added to a population restored from a checkpoint counts from the
            checkpoint's generation; one never told counts 0, 1, ...).
        best, mean, stdev, median: of the population's fitnesses (``stdev`` is the population
            standard deviation; ``median`` is ``None`` when the data it was restored from did
            not record it).
        species_sizes: species id -> number of members.
        species_fitness: species id -> ``species_fitness_func`` of its members' fitnesses.

    Implements: the per-generation numbers behind the study's NEAT figures (best, mean and
    species fitness, species diversity); species as in Stanley & Miikkulainen (2002),
    sec. 3.3 and 4.1.
    """

    generation: int
    best: float
    mean: float
    stdev: float
    median: float | None
    species_sizes: dict[int, int]
    species_fitness: dict[int, float]


class NotRecordedError(LookupError):
    """A StatisticsReporter was asked for something its data does not hold (the genomes, or
    the median fitness, of generations restored by ``StatisticsReporter.from_dict``)."""


SUMMARY_KEYS = (
    "generation",
    "best_fitness",
    "mean_fitness",
    "stdev_fitness",
    "median_fitness",
    "species_fitness_func",
    "species_ids",
    "species_sizes",
    "species_fitness",
)
"""The keys of ``StatisticsReporter.to_dict()``, all required by ``from_dict``."""


class StatisticsReporter(BaseReporter):
    """Collects per-generation statistics: the data behind the study's figures.

    At every ``post_evaluate`` it keeps a ``GenerationSummary`` (best, mean, stdev and median
    fitness, each species' size and fitness), a copy of the generation's best genome and every
    member's fitness by species. A species' fitness is the one NEAT itself uses for that
    species: the config's ``[DefaultStagnation] species_fitness_func`` (max, min, mean or
    median) of its members' fitnesses, as ``neatlite.stagnation.update_stagnation`` computes it
    (the study's Table II sets ``max``: a species is as fit as its best driver). neat-python's
    reporter always takes the mean; with its default ``species_fitness_func = mean`` the two
    agree.

    ``to_dict()`` writes the summaries as plain data and ``from_dict()`` restores a reporter
    from them whose ``get_*`` methods and savers return what the original's did. The
    per-genome data of restored generations is not in that data: ``most_fit_genomes`` and
    ``generation_statistics`` hold only the generations this reporter saw itself (the last
    ``len(most_fit_genomes)`` of ``summaries``; ``restored_generations`` counts the others),
    and ``best_genome()`` / ``best_genomes(n)`` raise ``NotRecordedError`` once any
    generation was restored rather than answer from part of the run.

    Attributes:
        summaries: one ``GenerationSummary`` per generation, in order.
        most_fit_genomes: a copy of the best genome of each generation seen live.
        generation_statistics: per generation seen live, ``{species id: {genome id: fitness}}``.
        species_fitness_func: the ``species_fitness_func`` of the run's config (recorded at
            each ``post_evaluate``; ``"mean"`` before the first).
        restored_generations: how many of ``summaries`` came from ``from_dict``.

    Implements: the per-generation statistics behind the study's NEAT figures (best, mean and
    species fitness, species diversity); species as in Stanley & Miikkulainen (2002),
    sec. 3.3, and species fitness as in sec. 4.1, with neat-python's species_fitness_func.
    """

    def __init__(self) -> None:
        self.summaries: list[GenerationSummary] = []
        self.most_fit_genomes: list = []
        self.generation_statistics: list[dict[int, dict[int, float]]] = []
        self.species_fitness_func = "mean"
        self.restored_generations = 0
        self._generation: int | None = None  # set by start_generation

    def start_generation(self, generation: int) -> None:
        self._generation = generation

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        self.species_fitness_func = config.stagnation.species_fitness_func
        members = {
            sid: {gid: g.fitness for gid, g in s.members.items()}
            for sid, s in species_set.species.items()
        }
        self.summaries.append(
            summarize_generation(
                self._next_generation_number(),
                [g.fitness for g in population.values()],
                members,
                self.species_fitness_func,
            )
        )
        self.most_fit_genomes.append(best_genome.copy())
        self.generation_statistics.append(members)
        self._generation = None

    def _next_generation_number(self) -> int:
        if self._generation is not None:
            return self._generation
        return self.summaries[-1].generation + 1 if self.summaries else 0

    def get_generations(self) -> list[int]:
        """The generation number of each summary."""
        return [s.generation for s in self.summaries]

    def get_fitness_mean(self) -> list[float]:
        return [s.mean for s in self.summaries]

    def get_fitness_stdev(self) -> list[float]:
        return [s.stdev for s in self.summaries]

    def get_fitness_median(self) -> list[float]:
        """Per generation, the median fitness.

        Raises:
            NotRecordedError: some generation was restored from data without its median.
        """
        missing = [s.generation for s in self.summaries if s.median is None]
        if missing:
            raise NotRecordedError(
                f"the median fitness of generations {missing} was not in the data restored "
                "by StatisticsReporter.from_dict"
            )
        return [s.median for s in self.summaries if s.median is not None]  # none missing

    def get_best_fitness(self) -> list[float]:
        return [s.best for s in self.summaries]

    def best_genome(self):
        """The best genome seen in any generation.

        Raises:
            NotRecordedError: some generations were restored by ``from_dict`` (their genomes
                are not kept).
        """
        self._require_genomes("best_genome()")
        return max(self.most_fit_genomes, key=lambda g: g.fitness)

    def best_genomes(self, n: int) -> list:
        """The ``n`` fittest of the generations' best genomes, fittest first.

        Raises:
            NotRecordedError: as ``best_genome()``.
        """
        self._require_genomes(f"best_genomes({n})")
        return sorted(self.most_fit_genomes, key=lambda g: g.fitness, reverse=True)[:n]

    def _require_genomes(self, asked: str) -> None:
        if self.restored_generations:
            raise NotRecordedError(
                f"{asked}: the genomes of the {self.restored_generations} generations restored "
                "by StatisticsReporter.from_dict are not kept; get_best_fitness() has their "
                "best fitness"
            )

    def _species_ids(self) -> list[int]:
        return sorted({sid for s in self.summaries for sid in s.species_sizes})

    def get_species_sizes(self) -> list[list[int]]:
        """Per generation, the size of every species ever seen (0 when absent)."""
        ids = self._species_ids()
        return [[s.species_sizes.get(sid, 0) for sid in ids] for s in self.summaries]

    def get_species_fitness(
        self, null_value: float | str | None = math.nan
    ) -> list[list[float | str | None]]:
        """Per generation, each species' fitness: ``species_fitness_func`` of its members'
        fitnesses (``null_value`` when absent)."""
        ids = self._species_ids()
        fitness = [s.species_fitness for s in self.summaries]
        return [[f[sid] if sid in f else null_value for sid in ids] for f in fitness]

    def to_dict(self) -> dict:
        """The summaries as plain data (JSON-ready; ``from_dict`` reads it back).

        Keys (``SUMMARY_KEYS``): one list entry per generation for ``generation``,
        ``best_fitness``, ``mean_fitness``, ``stdev_fitness``, ``median_fitness`` (``None``
        where not recorded), ``species_sizes`` and ``species_fitness`` (rows with one column
        per ``species_ids`` entry; an absent species has size 0 and fitness ``None``), and
        ``species_fitness_func``.
        """
        return {
            "generation": self.get_generations(),
            "best_fitness": self.get_best_fitness(),
            "mean_fitness": self.get_fitness_mean(),
            "stdev_fitness": self.get_fitness_stdev(),
            "median_fitness": [s.median for s in self.summaries],
            "species_fitness_func": self.species_fitness_func,
            "species_ids": self._species_ids(),
            "species_sizes": self.get_species_sizes(),
            "species_fitness": self.get_species_fitness(null_value=None),
        }

    @classmethod
    def from_dict(cls, data: dict) -> StatisticsReporter:
        """A reporter holding the summaries of ``data`` (as ``to_dict`` writes it).

        Its ``get_*`` methods return what the original's did; it holds no genomes of these
        generations (see the class docstring). It can go on collecting generations.

        Raises:
            ValueError: a key is missing, a list's length differs from the number of
                generations (or a row's from the number of species), a value is not a number,
                or a species' size and fitness disagree on whether it exists.
        """
        if not isinstance(data, dict):
            raise ValueError(f"statistics data must be a dict, not {type(data).__name__}")
        missing = [key for key in SUMMARY_KEYS if key not in data]
        if missing:
            raise ValueError(f"statistics data lacks the key(s) {', '.join(missing)}")
        func = data["species_fitness_func"]
        if func not in SPECIES_FITNESS:
            raise ValueError(
                f"species_fitness_func is {func!r}; expected one of {sorted(SPECIES_FITNESS)}"
            )
        reporter = cls()
        reporter.species_fitness_func = func
        reporter.summaries = _summaries_from_dict(data)
        reporter.restored_generations = len(reporter.summaries)
        return reporter

    def save_json(self, path: str | os.PathLike) -> None:
        """Write ``to_dict()`` as JSON, atomically."""
        atomic_write_text(os.fspath(path), json.dumps(self.to_dict(), indent=1) + "\n")

    def save_genome_fitness(self, path: str | os.PathLike = "fitness_history.csv") -> None:
        """CSV: generation, best, mean, stdev fitness."""
        rows = zip(
            self.get_generations(),
            self.get_best_fitness(),
            self.get_fitness_mean(),
            self.get_fitness_stdev(),
            strict=True,
        )
        _write_csv(path, ["generation", "best", "mean", "stdev"], [list(row) for row in rows])

    def save_species_count(self, path: str | os.PathLike = "speciation.csv") -> None:
        """CSV: generation, then the size of each species (one column per species id)."""
        header = ["generation"] + [f"species_{sid}" for sid in self._species_ids()]
        rows = zip(self.get_generations(), self.get_species_sizes(), strict=True)
        _write_csv(path, header, [[g, *r] for g, r in rows])

    def save_species_fitness(self, path: str | os.PathLike = "species_fitness.csv") -> None:
        """CSV: generation, then each species' fitness (``get_species_fitness``; empty when
        absent)."""
        header = ["generation"] + [f"species_{sid}" for sid in self._species_ids()]
        rows = zip(self.get_generations(), self.get_species_fitness(null_value=""), strict=True)
        _write_csv(path, header, [[g, *r] for g, r in rows])

    def save(self, prefix: str = "") -> None:
        """All three CSV files, with an optional path prefix."""
        self.save_genome_fitness(f"{prefix}fitness_history.csv")
        self.save_species_count(f"{prefix}speciation.csv")
        self.save_species_fitness(f"{prefix}species_fitness.csv")


def summarize_generation(
    generation: int,
    fitnesses: list[float],
    members: dict[int, dict[int, float]],
    species_fitness_func: str,
) -> GenerationSummary:
    """One generation's summary from the population's fitnesses and each species' members'
    (``{species id: {genome id: fitness}}``).

    Implements: species fitness as in Stanley & Miikkulainen (2002), sec. 4.1, with
    neat-python's species_fitness_func.
    """
    func = SPECIES_FITNESS[species_fitness_func]
    return GenerationSummary(
        generation=generation,
        best=max(fitnesses),
        mean=statistics.fmean(fitnesses),
        stdev=statistics.pstdev(fitnesses),
        median=statistics.median(fitnesses),
        species_sizes={sid: len(m) for sid, m in members.items()},
        species_fitness={sid: float(func(list(m.values()))) for sid, m in members.items()},
    )


def _summaries_from_dict(data: dict) -> list[GenerationSummary]:
    generations = _numbers(data, "generation", int)
    count = len(generations)
    best, mean, stdev = (_numbers(data, key, float, count) for key in _FITNESS_KEYS)
    median = _numbers(data, "median_fitness", float, count, nullable=True)
    ids = _numbers(data, "species_ids", int)
    if len(set(ids)) != len(ids):
        raise ValueError(f"species_ids repeats an id: {ids}")
    sizes = _table(data, "species_sizes", int, count, len(ids))
    fitness = _table(data, "species_fitness", float, count, len(ids))
    summaries = []
    for row, generation in enumerate(generations):
        present = [(sid, sizes[row][i], fitness[row][i]) for i, sid in enumerate(ids)]
        for sid, size, fit in present:
            if (size > 0) != (fit is not None):
                raise ValueError(
                    f"generation {generation}, species {sid}: size {size} but fitness {fit}; "
                    "a species exists (size > 0) exactly when it has a fitness"
                )
        summaries.append(
            GenerationSummary(
                generation=generation,
                best=best[row],
                mean=mean[row],
                stdev=stdev[row],
                median=median[row],
                species_sizes={sid: size for sid, size, fit in present if fit is not None},
                species_fitness={sid: fit for sid, size, fit in present if fit is not None},
            )
        )
    return summaries


_FITNESS_KEYS = ("best_fitness", "mean_fitness", "stdev_fitness")


def _numbers(
    data: dict, key: str, kind: type, count: int | None = None, nullable: bool = False
) -> list:
    """``data[key]`` as a list of ``kind`` (``None`` kept when ``nullable``), of ``count``
    entries when given."""
    values = data[key]
    if not isinstance(values, list):
        raise ValueError(f"{key} must be a list, not {type(values).__name__}")
    if count is not None and len(values) != count:
        raise ValueError(f"{key} has {len(values)} entries for {count} generations")
    return [_number(v, f"{key}[{i}]", kind, nullable) for i, v in enumerate(values)]


def _table(data: dict, key: str, kind: type, count: int, width: int) -> list[list]:
    """``data[key]`` as ``count`` rows of ``width`` numbers (``None`` allowed for floats)."""
    rows = data[key]
    if not isinstance(rows, list) or len(rows) != count:
        found = len(rows) if isinstance(rows, list) else type(rows).__name__
        raise ValueError(f"{key} must be a list of {count} rows (one per generation), not {found}")
    table = []
    for g, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != width:
            found = len(row) if isinstance(row, list) else type(row).__name__
            raise ValueError(f"{key}[{g}] must have {width} entries (one per species id): {found}")
        table.append(
            [_number(v, f"{key}[{g}][{i}]", kind, kind is float) for i, v in enumerate(row)]
        )
    return table


def _number(value, where: str, kind: type, nullable: bool):
    """``value`` as ``kind`` (``int`` or ``float``), or a ValueError naming ``where``."""
    if value is None and nullable:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where} must be a number, not {value!r}")
    if kind is int and not float(value).is_integer():
        raise ValueError(f"{where} must be a whole number, not {value!r}")
    return kind(value)


def _write_csv(path, header: list, rows: list) -> None:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    atomic_write_text(os.fspath(path), buf.getvalue())
