"""Reporters: statistics values and their CSV/JSON files, stdout report."""

import copy
import csv
import json
import statistics
from dataclasses import replace
from pathlib import Path

import pytest

from neatlite.config import Config, GenomeSection, NeatSection
from neatlite.population import Population
from neatlite.reporting import NotRecordedError, StatisticsReporter, StdOutReporter


@pytest.fixture
def run_xor(xor_eval_genomes):
    """``run_xor(reporter, generations=3, pop_size=20)``: an XOR run with ``reporter`` added;
    returns the population and the fitnesses seen in each generation."""

    def run(reporter, generations=3, pop_size=20):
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

    return run


def test_statistics_match_the_fitnesses_seen(tmp_path, run_xor):
    stats = StatisticsReporter()
    pop, seen = run_xor(stats)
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


def test_species_fitness_is_member_mean(run_xor):
    stats = StatisticsReporter()
    pop, seen = run_xor(stats, generations=1)
    (gen,) = stats.generation_statistics
    row = stats.get_species_fitness()[0]
    assert row == [statistics.fmean(gen[sid].values()) for sid in sorted(gen)]


def test_stdout_reporter_prints_the_essentials(capsys, run_xor):
    run_xor(StdOutReporter(show_species_detail=True), generations=2)
    out = capsys.readouterr().out
    assert "Running generation 0" in out and "Running generation 1" in out
    assert "average fitness" in out and "Best fitness" in out
    assert "Population of 20 members in" in out and "Generation time" in out
    assert "adj fit" in out


def test_species_fitness_follows_the_configs_species_fitness_func(xor_eval_genomes):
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


ROOT = Path(__file__).resolve().parents[2]
GETTERS = ("get_generations", "get_best_fitness", "get_fitness_mean", "get_fitness_stdev",
           "get_fitness_median", "get_species_sizes", "get_species_fitness")  # fmt: skip


@pytest.fixture(scope="module")
def xor_stats(xor_eval_genomes):
    """The statistics of 6 generations of the XOR example (seed 0)."""
    config = Config.from_file(ROOT / "examples" / "xor_config.ini")
    config = replace(config, neat=replace(config.neat, no_fitness_termination=True))
    stats = StatisticsReporter()
    pop = Population(config, seed=0)
    pop.add_reporter(stats)
    pop.run(xor_eval_genomes, 6)
    return stats


def same(a, b) -> bool:
    """Equal, NaN equal to NaN (an absent species' fitness)."""
    return json.dumps(a) == json.dumps(b)


@pytest.mark.slow
def test_from_dict_of_to_dict_gives_the_same_statistics(xor_stats, tmp_path):
    assert len(xor_stats.summaries) == 6 and len(xor_stats._species_ids()) > 1
    xor_stats.save_json(tmp_path / "stats.json")
    restored = StatisticsReporter.from_dict(json.loads((tmp_path / "stats.json").read_text()))
    for getter in GETTERS:
        assert same(getattr(restored, getter)(), getattr(xor_stats, getter)()), getter
    assert restored.species_fitness_func == xor_stats.species_fitness_func
    assert restored.to_dict() == xor_stats.to_dict()
    restored.save(str(tmp_path / "restored-"))
    xor_stats.save(str(tmp_path / "live-"))
    for name in ("fitness_history.csv", "speciation.csv", "species_fitness.csv"):
        assert (tmp_path / f"restored-{name}").read_text() == (
            tmp_path / f"live-{name}"
        ).read_text()


def test_summaries_are_the_fitnesses_of_each_generation(xor_stats):
    for summary, members in zip(xor_stats.summaries, xor_stats.generation_statistics, strict=True):
        fits = [f for m in members.values() for f in m.values()]
        assert (summary.best, summary.median) == (max(fits), statistics.median(fits))
        assert summary.species_sizes == {sid: len(m) for sid, m in members.items()}
    assert xor_stats.get_generations() == [0, 1, 2, 3, 4, 5]


def test_a_restored_reporter_keeps_no_genomes_and_says_so(xor_stats):
    restored = StatisticsReporter.from_dict(xor_stats.to_dict())
    assert restored.most_fit_genomes == [] and restored.generation_statistics == []
    assert restored.restored_generations == 6
    with pytest.raises(NotRecordedError, match="6 generations restored"):
        restored.best_genome()
    with pytest.raises(NotRecordedError, match="not kept"):
        restored.best_genomes(3)
    assert xor_stats.best_genome().fitness == max(xor_stats.get_best_fitness())


def test_a_restored_reporter_goes_on_collecting(xor_eval_genomes):
    config = Config(neat=NeatSection(pop_size=20, fitness_threshold=1e9),
                    genome=GenomeSection(num_inputs=2, num_outputs=1))  # fmt: skip
    live = StatisticsReporter()
    pop = Population(config, seed=3)
    pop.add_reporter(live)
    pop.run(xor_eval_genomes, 2)
    restored = StatisticsReporter.from_dict(live.to_dict())
    pop.add_reporter(restored)
    pop.run(xor_eval_genomes, 2)
    for getter in GETTERS:
        assert same(getattr(restored, getter)(), getattr(live, getter)()), getter
    assert len(restored.most_fit_genomes) == 2 and restored.restored_generations == 2


def test_an_unrecorded_median_is_an_error_not_a_number(xor_stats):
    data = xor_stats.to_dict()
    data["median_fitness"] = [None] * 6
    restored = StatisticsReporter.from_dict(data)
    assert restored.get_fitness_mean() == xor_stats.get_fitness_mean()
    with pytest.raises(NotRecordedError, match="median"):
        restored.get_fitness_median()


def broken(data: dict, key: str, value) -> dict:
    changed = copy.deepcopy(data)
    if value is DELETE:
        del changed[key]
    else:
        changed[key] = value(changed[key]) if callable(value) else value
    return changed


DELETE = object()


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("mean_fitness", DELETE, "lacks the key.*mean_fitness"),
        ("species_ids", DELETE, "lacks the key.*species_ids"),
        ("best_fitness", lambda v: v[:-1], "best_fitness has 5 entries for 6 generations"),
        ("species_sizes", lambda v: v + [v[-1]], "species_sizes must be a list of 6 rows"),
        ("species_fitness", lambda v: [v[0][:-1]] + v[1:], r"species_fitness\[0\] must have"),
        ("species_ids", lambda v: v + [v[0]], "repeats an id"),
        ("stdev_fitness", lambda v: ["x"] + v[1:], r"stdev_fitness\[0\] must be a number"),
        ("species_fitness_func", "best", "species_fitness_func is 'best'"),
        ("species_sizes", lambda v: [[0] * len(v[0])] + v[1:], "generation 0, species"),
    ],
)
def test_bad_data_is_a_value_error_naming_what_is_wrong(xor_stats, key, value, message):
    with pytest.raises(ValueError, match=message):
        StatisticsReporter.from_dict(broken(xor_stats.to_dict(), key, value))


def test_from_dict_wants_a_dict():
    with pytest.raises(ValueError, match="must be a dict, not list"):
        StatisticsReporter.from_dict([])
