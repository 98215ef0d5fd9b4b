"""Reporters: statistics values and their CSV/JSON files, stdout report."""

import csv
import json
import statistics

from neatlite.config import Config, GenomeSection, NeatSection
from neatlite.population import Population
from neatlite.reporting import StatisticsReporter, StdOutReporter
from tests.neatlite.core_helpers import xor_eval_genomes


def _run(reporter, generations=3, pop_size=20):
    config = Config(neat=NeatSection(pop_size=pop_size, fitness_threshold=1e9),
                    genome=GenomeSection(num_inputs=2, num_outputs=1))  # fmt: skip
    pop = Population(config, seed=3)
    pop.add_reporter(reporter)
    seen = []

    def fitness(genomes, cfg):
        xor_eval_genomes(genomes, cfg)
        seen.append([g.fitness for _, g in genomes])

    pop.run(fitness, generations)
    return pop, seen


def test_statistics_match_the_fitnesses_seen(tmp_path):
    stats = StatisticsReporter()
    pop, seen = _run(stats)
    assert stats.get_fitness_mean() == [statistics.fmean(f) for f in seen]
    assert stats.get_fitness_stdev() == [statistics.pstdev(f) for f in seen]
    assert stats.get_best_fitness() == [max(f) for f in seen]
    assert [sum(row) for row in stats.get_species_sizes()] == [20, 20, 20]
    assert stats.best_genome().fitness == max(max(f) for f in seen)
    stats.save(str(tmp_path) + "/")
    rows = list(csv.reader(open(tmp_path / "fitness_history.csv")))
    assert rows[0] == ["generation", "best", "mean", "stdev"] and len(rows) == 4
    assert float(rows[2][2]) == stats.get_fitness_mean()[1]
    sizes = list(csv.reader(open(tmp_path / "speciation.csv")))
    assert [sum(int(v) for v in r[1:]) for r in sizes[1:]] == [20, 20, 20]
    stats.save_json(tmp_path / "stats.json")
    data = json.loads((tmp_path / "stats.json").read_text())
    assert data["best_fitness"] == stats.get_best_fitness()
    assert len(data["species_fitness"]) == 3


def test_species_fitness_is_member_mean():
    stats = StatisticsReporter()
    pop, seen = _run(stats, generations=1)
    (gen,) = stats.generation_statistics
    row = stats.get_species_fitness()[0]
    assert row == [statistics.fmean(gen[sid].values()) for sid in sorted(gen)]


def test_stdout_reporter_prints_the_essentials(capsys):
    _run(StdOutReporter(show_species_detail=True), generations=2)
    out = capsys.readouterr().out
    assert "Running generation 0" in out and "Running generation 1" in out
    assert "average fitness" in out and "Best fitness" in out
    assert "Population of 20 members in" in out and "Generation time" in out
    assert "adj fit" in out


def test_species_fitness_follows_the_configs_species_fitness_func():
    """The study's Table II sets max: the reporter then gives each species its best member's
    fitness, the value the stagnation step records as the species' fitness."""
    from neatlite.config import StagnationSection

    config = Config(neat=NeatSection(pop_size=20, fitness_threshold=1e9),
                    genome=GenomeSection(num_inputs=2, num_outputs=1),
                    stagnation=StagnationSection(species_fitness_func="max"))  # fmt: skip
    stats = StatisticsReporter()
    pop = Population(config, seed=3)
    pop.add_reporter(stats)
    pop.run(xor_eval_genomes, 2)
    assert stats.species_fitness_func == "max"
    for gen, row in zip(stats.generation_statistics, stats.get_species_fitness(), strict=True):
        by_id = dict(zip(stats._species_ids(), row, strict=True))
        assert {sid: by_id[sid] for sid in gen} == {sid: max(m.values()) for sid, m in gen.items()}
        assert any(max(m.values()) != statistics.fmean(m.values()) for m in gen.values())
