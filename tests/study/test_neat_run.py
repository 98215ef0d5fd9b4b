"""The NEAT run's generation records: their fitness and species numbers are a
``neatlite.StatisticsReporter``'s, equal to ones computed here from the population, and the
figures are drawn from a reporter restored from them."""

import json
import math
import statistics
from dataclasses import dataclass, field

import numpy as np
import pytest

from neatlite.config import (
    Config,
    GenomeSection,
    NeatSection,
    SpeciesSetSection,
    StagnationSection,
)
from neatlite.population import Population
from neatlite.reporting import BaseReporter
from study import figures
from study.neat_fitness import GenerationDrive
from study.neat_run import GenerationRecorder
from tests.neatlite.core_helpers import xor_eval_genomes

RECORD_KEYS = [
    "generation", "best_fitness", "mean_fitness", "stdev_fitness", "best_ever_fitness",
    "n_species", "species_sizes", "species_fitness", "env_steps", "max_laps", "first_lap_step",
    "best_distance", "steps", "best_progress", "finished", "seconds",
]  # fmt: skip
SIX_FIGURES = {
    "fitness_best.png", "fitness_best_mean.png", "fitness_mean.png", "validation_score.png",
    "species_fitness.png", "species_diversity.png",
}  # fmt: skip


@dataclass
class XorDriver:
    """A stand-in for ``NeatDriver``: XOR fitness, and a made-up drive per generation."""

    generations: list[GenerationDrive] = field(default_factory=list)

    def __call__(self, genomes, config) -> None:
        xor_eval_genomes(genomes, config)
        k = len(self.generations)
        self.generations.append(GenerationDrive(100 + k, k, None, 1.5 * k, 10 + k))


class Snapshot(BaseReporter):
    """What the population holds at each post_evaluate, for computing the records here."""

    def __init__(self) -> None:
        self.seen: list[dict] = []

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        self.seen.append(
            {
                "fitnesses": [g.fitness for g in population.values()],
                "species": {
                    sid: [m.fitness for m in s.members.values()]
                    for sid, s in species_set.species.items()
                },
                "best": best_genome.fitness,
            }
        )


def evolve(out, generations: int = 4, records=None, population=None):
    config = Config(neat=NeatSection(pop_size=30, fitness_threshold=1e9),
                    genome=GenomeSection(num_inputs=2, num_outputs=1),
                    species_set=SpeciesSetSection(compatibility_threshold=0.5),
                    stagnation=StagnationSection(species_fitness_func="max"))  # fmt: skip
    driver, snapshot = XorDriver(), Snapshot()
    population = population or Population(config, seed=5)
    recorder = GenerationRecorder(out, driver, records or [], species_fitness_func="max")
    population.add_reporter(recorder)
    population.add_reporter(snapshot)
    population.run(driver, generations)
    return recorder, snapshot, population


def test_records_are_the_statistics_of_the_population(tmp_path):
    recorder, snapshot, _ = evolve(tmp_path)
    assert len(recorder.records) == 4
    assert max(len(s["species"]) for s in snapshot.seen) > 1  # species to tell apart
    members = [v for s in snapshot.seen for v in s["species"].values()]
    assert any(max(v) != statistics.fmean(v) for v in members)  # max, not the mean, is checked
    best_ever = -math.inf
    for g, (record, seen) in enumerate(zip(recorder.records, snapshot.seen, strict=True)):
        fits = seen["fitnesses"]
        best_ever = max(best_ever, *fits)
        assert list(record) == RECORD_KEYS
        assert record["generation"] == g
        assert record["best_fitness"] == max(fits) == seen["best"]
        assert record["best_ever_fitness"] == best_ever  # over all generations so far
        assert record["mean_fitness"] == statistics.fmean(fits)
        assert record["stdev_fitness"] == statistics.pstdev(fits)
        assert record["mean_fitness"] == pytest.approx(np.mean(fits), rel=1e-12)
        assert record["stdev_fitness"] == pytest.approx(np.std(fits), rel=1e-9, abs=1e-12)
        assert record["n_species"] == len(seen["species"])
        assert record["species_sizes"] == {str(k): len(v) for k, v in seen["species"].items()}
        assert record["species_fitness"] == {str(k): max(v) for k, v in seen["species"].items()}
        assert (record["env_steps"], record["steps"]) == (100 + g, 10 + g)
        assert record["seconds"] >= 0.0
    assert json.loads((tmp_path / "generations.json").read_text()) == recorder.records


def test_a_resumed_recorders_statistics_span_the_whole_run(tmp_path):
    first, _, population = evolve(tmp_path, generations=2)
    records = json.loads((tmp_path / "generations.json").read_text())
    resumed, _, _ = evolve(tmp_path, generations=2, records=records, population=population)
    stats = resumed.statistics
    assert stats.get_generations() == [0, 1, 2, 3] == [r["generation"] for r in resumed.records]
    assert stats.get_best_fitness() == [r["best_fitness"] for r in resumed.records]
    assert stats.get_fitness_mean() == [r["mean_fitness"] for r in resumed.records]
    assert stats.restored_generations == 2 and len(stats.most_fit_genomes) == 2


def test_neat_statistics_restores_the_records_numbers(tmp_path):
    recorder, _, _ = evolve(tmp_path)
    live = recorder.statistics
    restored = figures.neat_statistics(recorder.records, "max")
    for getter in ("get_generations", "get_best_fitness", "get_fitness_mean",
                   "get_fitness_stdev", "get_species_sizes"):  # fmt: skip
        assert getattr(restored, getter)() == getattr(live, getter)(), getter
    assert np.array_equal(
        restored.get_species_fitness(), live.get_species_fitness(), equal_nan=True
    )
    assert restored.species_fitness_func == "max"


@pytest.mark.slow
def test_neat_figures_writes_the_six_figures(tmp_path):
    recorder, _, _ = evolve(tmp_path / "run")
    records = [{**r, "validation_score": 0.1 * r["generation"]} for r in recorder.records]
    out = tmp_path / "figures"
    out.mkdir()
    paths = figures.neat_figures(records, out, yardstick=0.5, species_fitness_func="max")
    assert {p.name for p in paths} == SIX_FIGURES == {p.name for p in out.iterdir()}
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path.name
