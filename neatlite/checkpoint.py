"""Checkpoints: the whole run state in one gzip-compressed JSON file, written atomically.

A checkpoint holds the config (as INI text), the genomes, the species (with their histories
and representatives), the compatibility threshold, the innovation tracker, the genome id
counter, the generation number, the best genome so far and the generator's exact state.
Reporters are *not* saved (add them again after restoring). Because every random choice goes
through the saved generator, a run restored from the checkpoint written after generation g
continues exactly as the uninterrupted run would: same genomes, same fitnesses, same end.

JSON keeps floats exact (Python writes the shortest repr that reads back to the same double)
and, unlike pickle, a foreign or tampered file cannot execute code: it is rejected with a
``CheckpointError``.

Implements: neat-python's ``Checkpointer(generation_interval, filename_prefix=...)`` and
``restore_checkpoint(path)`` names, with complete and exact state.
"""

from __future__ import annotations

import gzip
import json
import os
import time
from typing import Any

import numpy as np

from neatlite import limits, records
from neatlite.config import Config
from neatlite.errors import (
    CheckpointError,
    ConfigError,
    FileReadError,
    GenomeError,
    GenomeFileError,
)
from neatlite.fileio import atomic_write_bytes, gunzip_limited, parse_json, read_limited
from neatlite.genome import Genome
from neatlite.innovation import InnovationTracker
from neatlite.population import Population, PopulationState
from neatlite.records import RecordError
from neatlite.reporting import BaseReporter
from neatlite.species import Species, SpeciesSet

CHECKPOINT_FORMAT = "neatlite-checkpoint"
CHECKPOINT_VERSION = 1


def species_set_to_dict(species_set: SpeciesSet) -> dict:
    """Plain data for a SpeciesSet: threshold, key counter and every species."""
    return {
        "threshold": species_set.threshold,
        "next_key": species_set.next_key,
        "species": [
            {
                "key": s.key,
                "created": s.created,
                "last_improved": s.last_improved,
                "representative": s.representative.to_dict(),
                "members": list(s.members),
                "fitness": s.fitness,
                "adjusted_fitness": s.adjusted_fitness,
                "fitness_history": s.fitness_history,
            }
            for s in species_set.species.values()
        ],
    }


def species_set_from_dict(
    data: dict,
    config: Config,
    population: dict[int, Genome],
    generation: int | None = None,
    where: str = "species_set",
) -> SpeciesSet:
    """Rebuild a SpeciesSet whose members are the genomes of ``population``.

    The species must split ``population`` exactly (every genome in one species), their keys
    must be unique and below ``next_key``, and with ``generation`` no species may be created
    or improved after it. Representatives must fit ``config.genome``.

    Raises:
        RecordError: a field is missing, has the wrong type, or breaks one of those rules.
    """
    species_set = SpeciesSet(config.species_set)
    threshold = records.number(data, "threshold", where)
    if threshold <= 0:
        raise RecordError(f"{where}.threshold: expected a number > 0, got {threshold}")
    species_set.threshold = threshold
    species_set.next_key = records.integer(data, "next_key", where, low=1)
    for index, record in enumerate(records.items(data, "species", where)):
        s = _species_from_record(record, f"{where}.species[{index}]", config, population)
        _check_species(s, f"{where}.species[{index}]", species_set, generation)
        species_set.species[s.key] = s
        for gid in s.members:
            species_set.genome_to_species[gid] = s.key
    unplaced = sorted(set(population) - set(species_set.genome_to_species))
    if unplaced:
        raise RecordError(f"{where}: genome {unplaced[0]} of the population is in no species")
    return species_set


def _species_from_record(
    record: object, where: str, config: Config, population: dict[int, Genome]
) -> Species:
    members = {}
    for gid in records.integers(record, "members", where):
        if gid not in population:
            raise RecordError(f"{where}.members: genome {gid} is not in the population")
        members[gid] = population[gid]
    return Species(
        key=records.integer(record, "key", where),
        created=records.integer(record, "created", where, low=0),
        last_improved=records.integer(record, "last_improved", where, low=0),
        representative=_genome(
            records.field(record, "representative", where), config, f"{where}.representative"
        ),
        members=members,
        fitness=records.number(record, "fitness", where, optional=True),
        adjusted_fitness=records.number(record, "adjusted_fitness", where, optional=True),
        fitness_history=records.numbers(record, "fitness_history", where),
    )


def _check_species(s: Species, where: str, species_set: SpeciesSet, generation: int | None):
    """A species' key is new and below next_key, its members in no other species, its dates
    not after ``generation``."""
    if s.key in species_set.species or not 1 <= s.key < species_set.next_key:
        raise RecordError(
            f"{where}.key: species {s.key} appears twice or is not in 1..next_key - 1 = "
            f"{species_set.next_key - 1}"
        )
    for gid in s.members:
        if gid in species_set.genome_to_species:
            other = species_set.genome_to_species[gid]
            raise RecordError(f"{where}.members: genome {gid} is also in species {other}")
    if generation is not None and not s.created <= s.last_improved <= generation:
        raise RecordError(
            f"{where}: created {s.created}, last improved {s.last_improved}: expected "
            f"created <= last improved <= the generation, {generation}"
        )


def population_to_dict(population: Population) -> dict:
    """The complete run state of ``population`` (its ``state()``) as plain, JSON-ready data."""
    state = population.state()
    best = state.best_genome
    return {
        "format": CHECKPOINT_FORMAT,
        "version": CHECKPOINT_VERSION,
        "config": population.config.to_ini(),
        "generation": state.generation,
        "next_genome_key": state.next_genome_key,
        "rng_state": state.rng_state,
        "tracker": state.tracker.to_dict(),
        "population": [g.to_dict() for g in state.population.values()],
        "species_set": species_set_to_dict(state.species_set),
        "best_genome": None if best is None else best.to_dict(),
    }


def population_from_dict(data: dict, config: Config | None = None) -> Population:
    """Rebuild a Population from ``population_to_dict`` output (``config`` overrides its own).

    Nothing is converted or guessed: every field must have its type, the generation must be
    >= 0, genome keys unique and below ``next_genome_key``, every genome valid for the config
    (no connection to a missing node, no cycle, ...), the species a partition of the
    population, the innovation tracker past every innovation number and node id in use, and
    ``rng_state`` a state numpy's generator accepts.

    Raises:
        CheckpointError: naming the first field that is wrong.
    """
    try:
        if config is None:
            config = Config.from_string(records.text(data, "config", "checkpoint"))
        state = _state_from_dict(data, config)
    except ConfigError as exc:
        raise CheckpointError(f"checkpoint.config: {exc}") from None
    except RecordError as exc:
        raise CheckpointError(str(exc)) from None
    return Population(config, initial_state=state)


def _state_from_dict(data: dict, config: Config) -> PopulationState:
    where = "checkpoint"
    generation = records.integer(data, "generation", where, low=0)
    population = _population(records.items(data, "population", where), config)
    next_genome_key = records.integer(data, "next_genome_key", where, low=1)
    if next_genome_key <= max(population):
        raise RecordError(
            f"{where}.next_genome_key: {next_genome_key}, but genome {max(population)} exists: "
            "the next child would get the key of a genome in use"
        )
    best_record = records.field(data, "best_genome", where)
    best = None if best_record is None else _genome(best_record, config, f"{where}.best_genome")
    species_set = species_set_from_dict(
        records.field(data, "species_set", where), config, population, generation
    )
    genomes = [*population.values(), *(s.representative for s in species_set.species.values())]
    tracker = InnovationTracker.from_dict(records.field(data, "tracker", where), f"{where}.tracker")
    _check_tracker(tracker, genomes + ([best] if best is not None else []), f"{where}.tracker")
    return PopulationState(
        population=population,
        species_set=species_set,
        generation=generation,
        tracker=tracker,
        rng_state=_rng_state(records.field(data, "rng_state", where), f"{where}.rng_state"),
        next_genome_key=next_genome_key,
        best_genome=best,
    )


def _genome(record: object, config: Config, where: str) -> Genome:
    """A genome record that must also be a valid genome for ``config``."""
    try:
        genome = Genome.from_dict(record, source=where)
        genome.validate(config.genome)
    except (GenomeFileError, GenomeError) as exc:
        raise RecordError(f"{where}: {exc}" if isinstance(exc, GenomeError) else str(exc)) from None
    return genome


def _population(genome_records: list, config: Config) -> dict[int, Genome]:
    if not genome_records:
        raise RecordError("checkpoint.population: the population is empty")
    if len(genome_records) > limits.MAX_POP_SIZE:
        message = limits.beyond("genomes in population", len(genome_records), "MAX_POP_SIZE")
        raise RecordError(f"checkpoint.population: {message}")
    population: dict[int, Genome] = {}
    for index, record in enumerate(genome_records):
        genome = _genome(record, config, f"checkpoint.population[{index}]")
        if genome.key in population:
            raise RecordError(
                f"checkpoint.population[{index}].key: genome {genome.key} appears twice"
            )
        population[genome.key] = genome
    return population


def _check_tracker(tracker: InnovationTracker, genomes: list[Genome], where: str) -> None:
    """The tracker's counters must lie past every innovation number and hidden node id in use,
    or new structure would collide with old."""
    innovations = [c.innovation for g in genomes for c in g.connections.values()]
    if innovations and tracker.next_innovation <= max(innovations):
        raise RecordError(
            f"{where}.next_innovation: {tracker.next_innovation}, but innovation "
            f"{max(innovations)} is in use"
        )
    nodes = [k for g in genomes for k in g.nodes]
    if nodes and tracker.next_node_id <= max(nodes):
        raise RecordError(
            f"{where}.next_node_id: {tracker.next_node_id}, but node {max(nodes)} is in use"
        )


def _rng_state(state: Any, where: str) -> dict[str, Any]:
    """``state`` if numpy's default generator accepts it (then a resumed run can draw)."""
    probe = np.random.default_rng()
    try:
        probe.bit_generator.state = state
    except (TypeError, ValueError, KeyError) as exc:
        name = type(probe.bit_generator).__name__
        raise RecordError(f"{where}: not a state of numpy's {name} generator ({exc})") from None
    return dict(probe.bit_generator.state)


def save_checkpoint(population: Population, path: str | os.PathLike) -> None:
    """Write ``population``'s whole state to ``path`` (gzip JSON, atomic).

    Implements: an atomic, complete checkpoint write.
    """
    text = json.dumps(population_to_dict(population), allow_nan=False, separators=(",", ":"))
    atomic_write_bytes(os.fspath(path), gzip.compress(text.encode("utf-8"), mtime=0))


def restore_checkpoint(path: str | os.PathLike, config: Config | None = None) -> Population:
    """The Population saved in a checkpoint file, ready to ``run`` on.

    Args:
        path: a file written by ``Checkpointer`` or ``save_checkpoint``.
        config: use this config instead of the one stored in the file.

    Raises:
        CheckpointError: missing, unreadable, corrupt or not a neatlite checkpoint.

    Implements: exact resumption of a checkpointed run.
    """
    path = os.fspath(path)
    try:
        packed = read_limited(path, "MAX_CHECKPOINT_FILE_BYTES")
        data = parse_json(gunzip_limited(packed, path, "MAX_CHECKPOINT_JSON_BYTES"), path)
    except FileReadError as exc:
        raise CheckpointError(f"{exc}: not a readable neatlite checkpoint") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path}: not a neatlite checkpoint (no {CHECKPOINT_FORMAT!r})")
    if data.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(
            f"{path}: checkpoint version {data.get('version')!r}, this neatlite reads "
            f"version {CHECKPOINT_VERSION}"
        )
    try:
        return population_from_dict(data, config)
    except CheckpointError as exc:
        raise CheckpointError(f"{path}: {exc}") from None


class Checkpointer(BaseReporter):
    """A reporter that saves a checkpoint every N generations and/or every T seconds.

    The file written at the end of a generation is named ``{filename_prefix}{g}`` where ``g``
    is the generation that a restored run evaluates first.

    Args:
        generation_interval: save when the next generation number is a multiple of this
            (``None``: never by count).
        time_interval_seconds: also save when this many seconds passed since the last save.
        filename_prefix: path prefix of the files.

    Implements: neat-python's Checkpointer interface, with exact resumption.
    """

    def __init__(
        self,
        generation_interval: int | None = 100,
        time_interval_seconds: float | None = None,
        filename_prefix: str = "neat-checkpoint-",
    ) -> None:
        self.generation_interval = generation_interval
        self.time_interval_seconds = time_interval_seconds
        self.filename_prefix = filename_prefix
        self.last_time = time.monotonic()
        self.population: Population | None = None
        self.saved: list[str] = []

    def bind(self, population: Population) -> None:
        self.population = population

    def end_generation(self, config, population, species_set) -> None:
        if self.population is None:
            raise CheckpointError("Checkpointer must be added with population.add_reporter()")
        generation = self.population.generation
        interval = self.generation_interval
        by_count = interval is not None and interval > 0 and generation % interval == 0
        by_time = (
            self.time_interval_seconds is not None
            and time.monotonic() - self.last_time >= self.time_interval_seconds
        )
        if by_count or by_time:
            self.save_checkpoint(self.population)

    def save_checkpoint(self, population: Population) -> str:
        """Save now; returns the file name.

        Implements: an atomic, complete checkpoint write.
        """
        path = f"{self.filename_prefix}{population.generation}"
        save_checkpoint(population, path)
        self.last_time = time.monotonic()
        self.saved.append(path)
        return path

    @staticmethod
    def restore_checkpoint(path: str | os.PathLike, config: Config | None = None) -> Population:
        """neat-python spelling: ``Checkpointer.restore_checkpoint(path)``.

        Implements: exact resumption of a checkpointed run.
        """
        return restore_checkpoint(path, config)
