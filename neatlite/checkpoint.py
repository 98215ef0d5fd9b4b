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

from neatlite import limits
from neatlite.config import Config
from neatlite.errors import CheckpointError, ConfigError, FileReadError, GenomeFileError
from neatlite.fileio import atomic_write_bytes, gunzip_limited, parse_json, read_limited
from neatlite.genome import Genome
from neatlite.innovation import InnovationTracker
from neatlite.population import Population, PopulationState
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


def species_set_from_dict(data: dict, config: Config, population: dict[int, Genome]) -> SpeciesSet:
    """Rebuild a SpeciesSet whose members are the genomes of ``population``."""
    species_set = SpeciesSet(config.species_set)
    species_set.threshold = float(data["threshold"])
    species_set.next_key = int(data["next_key"])
    for d in data["species"]:
        members = {int(gid): population[int(gid)] for gid in d["members"]}
        s = Species(
            int(d["key"]), int(d["created"]), int(d["last_improved"]),
            Genome.from_dict(d["representative"]), members, d["fitness"],
            d["adjusted_fitness"], [float(f) for f in d["fitness_history"]],
        )  # fmt: skip
        species_set.species[s.key] = s
        for gid in members:
            species_set.genome_to_species[gid] = s.key
    return species_set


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
    """Rebuild a Population from ``population_to_dict`` output (``config`` overrides)."""
    if config is None:
        config = Config.from_string(data["config"])
    if len(data["population"]) > limits.MAX_POP_SIZE:
        message = limits.beyond("genomes in population", len(data["population"]), "MAX_POP_SIZE")
        raise CheckpointError(message)
    genomes = [Genome.from_dict(g) for g in data["population"]]
    population = {g.key: g for g in genomes}
    best = data["best_genome"]
    state = PopulationState(
        population=population,
        species_set=species_set_from_dict(data["species_set"], config, population),
        generation=int(data["generation"]),
        tracker=InnovationTracker.from_dict(data["tracker"]),
        rng_state=data["rng_state"],
        next_genome_key=int(data["next_genome_key"]),
        best_genome=None if best is None else Genome.from_dict(best),
    )
    return Population(config, initial_state=state)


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
    except (KeyError, TypeError, ValueError, GenomeFileError, ConfigError) as exc:
        raise CheckpointError(f"{path}: malformed checkpoint ({exc!r})") from None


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
        by_count = bool(self.generation_interval) and generation % self.generation_interval == 0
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
